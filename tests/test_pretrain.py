"""qdp pretrain: targets, the best-checkpoint fallback, the record, and --finalize of an unfinished run."""

import dataclasses
import json
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

import qdp.engine.pretrain as pretrain_module
from qdp.config import config_hash, make_config, to_dict
from qdp.engine.pretrain import TargetWatcher, pretrain
from qdp.files import file_sha256
from qdp.tasks import get_card

TINY = {"td3.hidden": 32, "td3.batch_size": 32, "td3.learning_starts_episodes": 0.5, "eval_every": 0,
        "eval_episodes": 1}


def test_unreached_targets_fall_back_to_the_best_checkpoint(tmp_path):
    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0, 1), "total_steps": 800, **TINY})
    card = dataclasses.replace(get_card("pendulum"), expert_target=-1.0, subexpert_target=-2.0)  # out of reach
    record = pretrain(config, card, tmp_path, eval_episodes=2)
    for name in ("expert", "subexpert"):
        assert record[name]["target_reached"] is False
        assert record[name]["sha256"] == file_sha256(tmp_path / f"{name}.pt")
        assert len(record[name]["eval_returns"]) == 2
    on_disk = json.loads((tmp_path / "expert.json").read_text())
    assert on_disk["training_complete"] is True and on_disk["steps_trained"] == 800
    assert on_disk["config_sha256"] == config_hash(on_disk["config"]) == config_hash(to_dict(config))


@pytest.mark.parametrize("task", ["pendulum", "lunarlander", "bipedal_hardcore", "walker2d"])
def test_shipped_expert_records_hash_their_config(task):
    record = json.loads((Path(__file__).resolve().parent.parent / "experts" / task / "expert.json").read_text())
    assert record["config_sha256"] == config_hash(record["config"])


def test_finalize_writes_experts_from_an_unfinished_run(tmp_path):
    args = [sys.executable, "-m", "qdp.cli", "pretrain", "--task", "pendulum", "--seeds", "0", "--total-steps",
            "100000", "--out", str(tmp_path), "--checkpoint-every", "400", "--eval-episodes", "2", "--set",
            "td3.hidden=32", "td3.batch_size=32", "td3.learning_starts_episodes=0.5", "threads=1"]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 240
    while not list(tmp_path.glob("run/.partial*/state.pt")) and time.monotonic() < deadline:
        time.sleep(0.1)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "resume" in err
    done = subprocess.run(args + ["--finalize"], capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stderr
    record = json.loads((tmp_path / "expert.json").read_text())
    assert record["training_complete"] is False and record["steps_trained"] >= 400
    assert (tmp_path / "run" / "seed0" / "episodes.partial.csv").exists()
    assert list(tmp_path.glob("run/.partial*/state.pt"))  # still resumable


def test_ladder_rungs_and_the_subexpert_chosen_by_level(tmp_path, monkeypatch):
    card = dataclasses.replace(get_card("pendulum"), subexpert_target=None, subexpert_level=0.5)  # expert -200
    watcher = TargetWatcher(card, tmp_path)
    saved = []
    monkeypatch.setattr(watcher, "_save", lambda trainer, k, name: saved.append(name))
    trainer = SimpleNamespace(config=SimpleNamespace(seeds=(7,)), finish_early=False)
    # rungs at least (-200 - -1200) / 50 = 20 apart, taken only on a new best
    for i, ema in enumerate([-1200, -1250, -1190, -1180, -1100, -1099, -700, -300, -350]):
        watcher(trainer, 0, {"r_episode": ema, "step": 100 * i, "episode": i + 1})
    assert [r["r_episode"] for r in watcher.state["ladder"]] == [-1200, -1180, -1100, -700, -300]
    assert saved.count("ladder/rung004.pt") == 1 and not trainer.finish_early
    monkeypatch.setattr(pretrain_module, "random_policy_return", lambda card, reward: (-1200.0, 50.0))
    (info, source), choice = pretrain_module._rung_at_level(card, watcher.state, tmp_path)
    # goal -1200 + 0.5 * (-300 + 1200) = -750: the nearest rung is -700
    assert choice["goal"] == -750 and info["r_episode"] == -700 and source.name == "rung003.pt"
    watcher(trainer, 0, {"r_episode": -150, "step": 1000, "episode": 10})
    assert trainer.finish_early  # by level, only the expert target ends pretraining early
