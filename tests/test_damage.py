"""Damage to a stopped run's work folder is refused by name, not resumed (issue 33): the checkpoint carries the
SHA-256 of its payload and of the log rows it covers, and the folder's config.json must be the checkpoint's run."""

import json
import re
import shutil

import pandas as pd
import pytest

from conftest import TINY
from qdp.config import make_config
from qdp.engine.train import Trainer
from qdp.errors import ConfigError
from qdp.tasks import get_card

CARD = get_card("pendulum")
CONFIG = make_config({"task": "pendulum", "method": "td3", "seeds": (0,), "total_steps": 600, **TINY})
WORK = ".partial-s0"


class Stop(BaseException):
    """The process ends (a kill) after the checkpoint at step 400."""


def _run(out, stop_after: int | None = None):
    trainer = Trainer(CONFIG, CARD, out, checkpoint_every=400)
    if stop_after is not None:
        step_once = trainer.step_once

        def step():
            if trainer.step == stop_after:
                raise Stop
            step_once()
        trainer.step_once = step
    try:
        trainer.run()
    finally:
        trainer.close()


def _logs(out):
    return pd.read_csv(out / "seed0" / "episodes.csv").drop(columns="wall_time")


@pytest.fixture(scope="module")
def stopped(tmp_path_factory):
    """(a run folder stopped at step 450, its checkpoint at step 400; the uninterrupted run's episodes)."""
    root = tmp_path_factory.mktemp("damage")
    _run(root / "whole")
    with pytest.raises(Stop):
        _run(root / "stopped", stop_after=450)
    assert (root / "stopped" / WORK / "state.pt").exists()
    return root / "stopped", _logs(root / "whole")


def _flip_checkpoint_bytes(work):
    data = bytearray((work / "state.pt").read_bytes())
    middle = len(data) // 2
    data[middle:middle + 8] = bytes(b ^ 0xFF for b in data[middle:middle + 8])
    (work / "state.pt").write_bytes(bytes(data))


def _junk_log_line(work):
    log = work / "seed0" / "episodes.csv"
    lines = log.read_text().splitlines(keepends=True)
    log.write_text("".join(lines[:2] + ["1,2\n"] + lines[2:]))  # among the rows the checkpoint covers


def _edit_record(work):
    record = json.loads((work / "config.json").read_text())
    record["config"]["td3"]["gamma"] = 0.5
    (work / "config.json").write_text(json.dumps(record))


DAMAGE = {
    "checkpoint bytes": (_flip_checkpoint_bytes, "state.pt is damaged"),
    "junk log line": (_junk_log_line, "episodes.csv: the rows the checkpoint"),
    "edited config.json": (_edit_record,
                           "records another config than the checkpoint beside it (differs in: td3.gamma)"),
    "deleted config.json": (lambda work: (work / "config.json").unlink(), "config.json is missing or unreadable"),
    "malformed config.json": (lambda work: (work / "config.json").write_text("{not json"), "missing or unreadable"),
}


@pytest.mark.parametrize("case", DAMAGE)
def test_damage_is_refused_by_name_and_nothing_is_lost(stopped, tmp_path, case):
    folder, _ = stopped
    out = shutil.copytree(folder, tmp_path / "out")
    damage, message = DAMAGE[case]
    damage(out / WORK)
    before = sorted((p.name, p.stat().st_size) for p in (out / WORK).rglob("*") if p.is_file())
    with pytest.raises(ConfigError, match=re.escape(message)):
        _run(out)
    after = sorted((p.name, p.stat().st_size) for p in (out / WORK).rglob("*") if p.is_file())
    assert after == before  # refused before anything was truncated or rewritten


def test_an_undamaged_stopped_run_resumes_to_the_uninterrupted_logs(stopped, tmp_path):
    folder, whole = stopped
    out = shutil.copytree(folder, tmp_path / "out")
    _run(out)
    pd.testing.assert_frame_equal(_logs(out), whole)
