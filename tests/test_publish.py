"""Publishing a trained run is one step that the same command finishes (issue 33): a fault (a full disk, a kill) at
every file operation of publish, then the same run again, gives the uninterrupted run's published files, and
nothing is trained again."""

import errno
import json
import shutil

import pandas as pd
import pytest

from conftest import TINY
from qdp.config import make_config
from qdp.engine import rundir
from qdp.engine.rundir import AlreadyComplete
from qdp.engine.train import Trainer
from qdp.tasks import get_card

CARD = get_card("pendulum")
CONFIG = make_config({"task": "pendulum", "method": "td3", "seeds": (0, 1), "total_steps": 400, **TINY})


class Fault(BaseException):
    """A kill: nothing after it runs (BaseException, so no `except Exception` in the code swallows it)."""


def _run(out):
    trainer = Trainer(CONFIG, CARD, out, checkpoint_every=200)
    try:
        trainer.run()
    finally:
        trainer.close()
    return trainer


def _faulty(monkeypatch, at: int, fault: BaseException) -> list:
    """Make publish's file operation number `at` (0-based) raise `fault`; returns the list of operations done."""
    done = []
    for name in ("_move", "_copy"):
        real = getattr(rundir, name)

        def op(src, dst, real=real, name=name):
            if len(done) == at:
                raise fault
            real(src, dst)
            done.append((name, dst.name))
        monkeypatch.setattr(rundir, name, op)
    return done


def _published(out) -> dict:
    """Every published file's content: logs without their wall-clock column, actors as tensors, records as text."""
    content = {}
    for path in sorted(p for p in out.rglob("*") if p.is_file()):
        key = str(path.relative_to(out))
        if path.suffix == ".csv":
            content[key] = pd.read_csv(path).drop(columns="wall_time", errors="ignore").to_csv(index=False)
        elif path.suffix == ".json":  # the record, less the revision (a commit between two runs changes it)
            content[key] = {k: v for k, v in json.loads(path.read_text()).items() if k != "git"}
        else:
            content[key] = path.read_bytes()
    return content


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """(the uninterrupted run's published files, a work folder trained to the end whose publish wrote its journal
    and stopped before its first file operation, the number of file operations a publish makes)."""
    root = tmp_path_factory.mktemp("publish")
    _run(root / "whole")
    with pytest.MonkeyPatch.context() as mp:
        _faulty(mp, 0, Fault())
        with pytest.raises(Fault):
            _run(root / "stopped")
    with pytest.MonkeyPatch.context() as mp:
        done = _faulty(mp, 10**6, Fault())
        with pytest.raises(AlreadyComplete):
            _run(shutil.copytree(root / "stopped", root / "count"))
    return _published(root / "whole"), root / "stopped", len(done)


@pytest.mark.parametrize("fault", [Fault(), OSError(errno.ENOSPC, "No space left on device")], ids=["kill", "full"])
def test_a_fault_at_any_point_of_publish_is_finished_by_the_same_command(trained, tmp_path, monkeypatch, fault):
    whole, stopped, operations = trained
    assert operations == 2 * 4 + 1 + 2  # per seed: final.pt, evals.csv, eval_returns.csv, config.json; out/config.json;
    # 2 episodes.csv
    for at in range(operations):
        out = shutil.copytree(stopped, tmp_path / f"at{at}")
        with monkeypatch.context() as mp:
            _faulty(mp, at, fault)
            with pytest.raises(type(fault)):
                _run(out)
        assert not rundir.RunDir.completion_marker(out, CONFIG.seeds).exists()  # not complete: the marker is last
        with pytest.raises(AlreadyComplete, match="finished publishing"):
            _run(out)  # the same command: it finishes the publish in `lock`, before any step
        assert _published(out) == whole, f"a fault at publish operation {at}"
        assert not (out / ".partial-s0-1").exists()


def test_a_publish_stopped_before_its_journal_resumes_training_from_the_checkpoint(tmp_path, monkeypatch):
    """Before the journal exists nothing was moved: the run is unfinished, and the same command trains on from its
    last checkpoint to the same logs."""
    whole = tmp_path / "whole"
    _run(whole)
    out = tmp_path / "out"
    real = rundir.write_json

    def no_journal(path, data):
        if path.name == "publish.json":
            raise Fault()
        real(path, data)

    with monkeypatch.context() as mp:
        mp.setattr(rundir, "write_json", no_journal)
        with pytest.raises(Fault):
            _run(out)
    assert not (out / ".partial-s0-1" / "publish.json").exists() and (out / ".partial-s0-1" / "state.pt").exists()
    _run(out)
    assert _published(out) == _published(whole)


def test_a_completed_run_is_trained_again_unless_asked_to_skip(tmp_path):
    """The default (pretraining's, a bench's) trains a completed folder again; only skip_if_complete (the CLI
    without --force) refuses it."""
    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0,), "total_steps": 200, **TINY})
    out = tmp_path / "run"
    for _ in range(2):
        trainer = Trainer(config, CARD, out)
        trainer.run()
        trainer.close()
    assert len(pd.read_csv(out / "seed0" / "episodes.csv")) == 1
    skipping = Trainer(config, CARD, out, skip_if_complete=True)
    with pytest.raises(AlreadyComplete):
        skipping.run()
    skipping.close()
