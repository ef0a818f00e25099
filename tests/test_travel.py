"""`qdp pack` / `qdp unpack`: a stopped run's work folder travels as B's actions and comes back bit for bit."""

import io
import json
import lzma
import shutil

import numpy as np
import pandas as pd
import pytest
import torch

from conftest import TINY, make_policy_file
from qdp.cli import main as cli
from qdp.config import make_config
from qdp.engine import checkpoint, travel
from qdp.engine.train import Interrupted, Trainer
from qdp.errors import ConfigError
from qdp.provenance import cpu_description
from qdp.runfiles import work_dir
from qdp.tasks import get_card


def _run(config, task, out, expert=None, stop_at=None):
    """Train `config` into `out`; with stop_at, stop there as SIGTERM does (a checkpoint at that step, mid-episode)."""
    trainer = Trainer(config, get_card(task), out, expert=expert)
    step_once = trainer.step_once

    def step_then_stop():
        step_once()
        if trainer.step == stop_at:
            trainer._request_stop(None, None)

    trainer.step_once = step_then_stop
    try:
        trainer.run()
    except Interrupted:
        pass
    finally:
        trainer.close()


def _same(a, b, where=""):
    """Two checkpoint states are equal, tensor for tensor."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for key in a:
            _same(a[key], b[key], f"{where}.{key}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f"{where}[{i}]")
    elif torch.is_tensor(a):
        assert torch.equal(a, b) or torch.allclose(a, b, rtol=0, atol=0, equal_nan=True), where
    elif isinstance(a, np.ndarray):
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), where  # (R_episode is NaN before an episode)
    else:
        assert a == b, where


def _valid_pairs(human):
    """B_h's valid (obs, act) pairs per seed, oldest first (what sampling can read)."""
    slots = human["obs"].shape[1]
    return [(human["obs"][k, s], human["act"][k, s]) for k in range(len(human["ptr"]))
            for s in [torch.from_numpy(travel._valid_slots(int(human["ptr"][k]), int(human["size"][k]), slots))]]


@pytest.mark.parametrize("task, method, steps, stop_at", [("pendulum", "qdp-hrl", 1400, 900),
                                                          ("lunarlander", "phrl", 1200, 700),
                                                          ("bipedal_hardcore", "td3", 900, 500)])
def test_a_packed_run_unpacks_to_its_checkpoint_and_resumes_to_the_uninterrupted_logs(tmp_path, task, method, steps,
                                                                                       stop_at):
    # pendulum's episodes end by truncation (B_h filled by the rule), lunarlander's by termination (Box2D), the
    # hardcore walker's by a fall (its -100 replaced by -1: the card's wrapper replays too)
    expert = make_policy_file(tmp_path / "expert.pt", task)
    config = make_config({"task": task, "method": method, "seeds": (0, 1), "total_steps": steps, **TINY,
                          "advice.return_gate": 1e9, "eval_every": 500})
    _run(config, task, tmp_path / "whole", expert)
    _run(config, task, tmp_path / "stopped", expert, stop_at=stop_at)
    work = work_dir(tmp_path / "stopped", (0, 1))
    assert cli(["pack", str(work), "--to", str(tmp_path / "run.travel")]) == 0
    moved = work_dir(tmp_path / "moved", (0, 1))
    assert cli(["unpack", str(tmp_path / "run.travel"), "--to", str(moved)]) == 0

    before, after = checkpoint.read_raw(work / "state.pt"), checkpoint.read_raw(moved / "state.pt")
    human_before, human_after = before["parts"]["advice"].pop("human"), after["parts"]["advice"].pop("human")
    _same(before, after)  # B whole, the learner, the streams, the book, the logs' lengths
    if method == "qdp-hrl":
        assert int(human_before["size"].sum()) > 0  # the test covers B_h rows
        _same(_valid_pairs(human_before), _valid_pairs(human_after))
    for name in ("seed0/episodes.csv", "seed1/evals.csv"):
        assert (moved / name).read_bytes() == (work / name).read_bytes()
    record = json.loads((moved / "config.json").read_text())
    (move,) = record.pop("moves")  # the record says where the run went on, and from which step
    assert record == json.loads((work / "config.json").read_text())
    assert move.pop("date") and move == {"step": stop_at, "packed_on": cpu_description(),
                                         "unpacked_on": cpu_description()}

    _run(config, task, tmp_path / "moved", expert)  # resumes the unpacked folder
    for seed in (0, 1):
        for name in ("episodes.csv", "evals.csv"):
            a = pd.read_csv(tmp_path / "whole" / f"seed{seed}" / name).drop(columns="wall_time")
            b = pd.read_csv(tmp_path / "moved" / f"seed{seed}" / name).drop(columns="wall_time")
            pd.testing.assert_frame_equal(a, b)


@pytest.fixture
def packed(tmp_path):
    """A TD3 pendulum run stopped at step 500 and packed: (work folder, packed file)."""
    config = make_config({"task": "pendulum", "method": "td3", "seeds": (3,), "total_steps": 800, **TINY})
    _run(config, "pendulum", tmp_path / "run", stop_at=500)
    work = work_dir(tmp_path / "run", (3,))
    travel.pack(work, tmp_path / "run.travel")
    return work, tmp_path / "run.travel"


def _rewrite(path, change):
    payload = travel.read(path)
    change(payload)
    raw = io.BytesIO()
    torch.save(payload, raw)
    data = path.read_bytes()
    head = data[: data.index(b"\n", len(travel.MAGIC)) + 1]
    path.write_bytes(head + lzma.compress(raw.getvalue()))


def test_an_episode_that_replays_differently_is_named_and_nothing_is_written(packed, tmp_path):
    _, file = packed

    def change(payload):  # one action of episode 1 (steps 200-399) moved: that episode no longer matches
        payload["state"]["parts"]["buffer"]["act"][0, 250, 0] += 0.5

    _rewrite(file, change)
    with pytest.raises(ConfigError, match=r"seed 3's episode 1 \(steps 200-400\) replays differently"):
        travel.unpack(file, tmp_path / "back")
    assert not (tmp_path / "back").exists()


def test_bad_input_is_refused_by_name(packed, tmp_path):
    work, file = packed
    data = file.read_bytes()
    (tmp_path / "cut.travel").write_bytes(data[: len(data) // 2])
    with pytest.raises(ConfigError, match="cut.travel is damaged"):
        travel.read(tmp_path / "cut.travel")
    with pytest.raises(ConfigError, match="not a packed work folder"):
        travel.read(work / "config.json")
    with pytest.raises(ConfigError, match="exists and is not empty"):
        travel.unpack(file, work)
    with pytest.raises(ConfigError, match="holds no checkpoint"):
        travel.pack(tmp_path, tmp_path / "x.travel")
    assert cli(["unpack", str(work / "config.json")]) == 2  # no .travel suffix and no --to


def test_a_wrapped_buffer_is_refused(tmp_path):
    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0,), "total_steps": 800,
                          "td3.buffer_size": 300, **TINY})
    _run(config, "pendulum", tmp_path / "run", stop_at=500)
    with pytest.raises(ConfigError, match="B has wrapped"):
        travel.pack(work_dir(tmp_path / "run", (0,)), tmp_path / "x.travel")


def test_a_folder_being_trained_into_is_not_packed(packed, tmp_path):
    import fcntl

    work, _ = packed
    with open(work / "lock", "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        with pytest.raises(ConfigError, match="a process is training into"):
            travel.pack(work, tmp_path / "y.travel")


def test_advised_rows_are_found_in_order_or_not_at_all():
    rng = np.random.default_rng(1)
    b_obs, b_act = rng.normal(size=(50, 3)).astype(np.float32), rng.normal(size=(50, 2)).astype(np.float32)
    rows = np.array([2, 7, 8, 30, 49])
    assert travel._advised_rows(b_obs, b_act, b_obs[rows], b_act[rows]).tolist() == rows.tolist()
    assert travel._advised_rows(b_obs, b_act, b_obs[:0], b_act[:0]).tolist() == []
    other = b_act[rows].copy()
    other[1, 0] += 1.0  # a pair that is no B row (a rule storing another action than the executed one)
    assert travel._advised_rows(b_obs, b_act, b_obs[rows], other) is None
    assert travel._advised_rows(b_obs, b_act, b_obs[rows[::-1]], b_act[rows[::-1]]) is None  # out of order
    assert travel._valid_slots(ptr=1, size=3, slots=5).tolist() == [3, 4, 0]


def test_the_header_says_what_a_packed_file_holds(packed):
    _, file = packed
    assert travel.header(file) == {"task": "pendulum", "method": "td3", "seeds": [3], "step": 500,
                                   "total_steps": 800, "cpu": cpu_description()}


def test_pack_keeps_the_work_folder(packed, tmp_path):
    work, file = packed
    copy = shutil.copytree(work, tmp_path / "copy")
    travel.pack(work, tmp_path / "again.travel")
    assert sorted(p.name for p in work.rglob("*")) == sorted(p.name for p in copy.rglob("*"))
    assert (work / "state.pt").read_bytes() == (copy / "state.pt").read_bytes()
