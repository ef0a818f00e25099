"""qdp pretrain: targets, the best-checkpoint fallback, the record, and --finalize of an unfinished run."""

import json
import signal
import subprocess
import sys
import time

from qdp.config import make_config
from qdp.policy_io import file_sha256
from qdp.pretrain import pretrain
from qdp.tasks import get_card

TINY = {"td3.hidden": 32, "td3.batch_size": 32, "td3.learning_starts_episodes": 0.5, "eval_every": 0,
        "eval_episodes": 1}


def test_unreached_targets_fall_back_to_the_best_checkpoint(tmp_path):
    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0, 1), "total_steps": 800, **TINY})
    record = pretrain(config, get_card("pendulum"), tmp_path, eval_episodes=2)
    for name in ("expert", "subexpert"):
        assert record[name]["target_reached"] is False  # -200 / -400 are out of reach in 800 steps
        assert record[name]["sha256"] == file_sha256(tmp_path / f"{name}.pt")
        assert len(record[name]["eval_returns"]) == 2
    on_disk = json.loads((tmp_path / "expert.json").read_text())
    assert on_disk["training_complete"] is True and on_disk["steps_trained"] == 800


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
