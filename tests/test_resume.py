"""A run stopped past a checkpoint (a crash in-process, kill -9 of the CLI) resumes to an uninterrupted run's logs."""

import random
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

from conftest import TINY, make_policy_file
from qdp.config import make_config
from qdp.engine.train import Trainer
from qdp.tasks import get_card

ARGS = ["train", "--task", "pendulum", "--method", "qdp-hrl", "--seeds", "0", "1", "--total-steps", "1600",
        "--checkpoint-every", "250", "--set", "td3.hidden=32", "td3.batch_size=32", "td3.learning_starts_episodes=0.5",
        "eval_every=400", "eval_episodes=1", "threads=1", "td3.compile=false",
        "td3.hidden_dtype=float32"]


def command(out, expert):
    return [sys.executable, "-m", "qdp.cli", *ARGS, "--out", str(out), "--expert", str(expert)]


def _rows(path) -> int:
    return max(0, len(path.read_text().splitlines()) - 1) if path.is_file() else 0


def test_a_crash_after_rows_past_the_checkpoint_resumes_to_the_whole_runs_logs(tmp_path):
    # no timing involved: the crash is raised from the episode hook at step 600, after the checkpoint at step
    # 500 and after episode 3's row (written at step 600) reached the log; the resume must cut that row
    expert = make_policy_file(tmp_path / "expert.pt", "pendulum")
    config = make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (0, 1), "total_steps": 1000,
                          **TINY, "eval_every": 300})

    def run(out, hook=None):
        trainer = Trainer(config, get_card("pendulum"), out, expert=expert, checkpoint_every=250)
        trainer.on_episode = hook
        try:
            trainer.run()
        finally:
            trainer.close()

    run(tmp_path / "whole")
    out = tmp_path / "crashed"
    seen = {}

    def crash(trainer, k, row):
        if trainer.step >= 600 and k == trainer.E - 1:
            seen["rows"] = _rows(trainer.partial / "seed0" / "episodes.csv")
            raise RuntimeError("simulated crash")

    with pytest.raises(RuntimeError, match="simulated crash"):
        run(out, crash)
    assert seen["rows"] == 3  # one row more than the checkpoint at step 500 holds
    run(out)
    for seed in (0, 1):
        for name in ("episodes.csv", "evals.csv"):
            a = pd.read_csv(tmp_path / "whole" / f"seed{seed}" / name).drop(columns="wall_time")
            b = pd.read_csv(out / f"seed{seed}" / name).drop(columns="wall_time")
            pd.testing.assert_frame_equal(a, b)


def test_kill_9_and_resume_gives_identical_logs(tmp_path):
    expert = make_policy_file(tmp_path / "expert.pt", "pendulum")
    reference = tmp_path / "reference"
    subprocess.run(command(reference, expert), check=True, capture_output=True, timeout=600)
    out = tmp_path / "killed"
    rng = random.Random(14)  # seeded: the same delays each run
    kills = 0
    for _ in range(3):  # kill up to three times, each after a row past the latest checkpoint was written
        proc = subprocess.Popen(command(out, expert), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 120
        while not list(out.glob(".partial*/state.pt")) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        logs = list(out.glob(".partial*/seed0/episodes.csv"))
        start = _rows(logs[0]) if logs else 0
        while logs and _rows(logs[0]) <= start and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(rng.uniform(0.0, 0.3))
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
            kills += 1
        proc.wait()
    subprocess.run(command(out, expert), check=True, capture_output=True, timeout=600)
    assert kills >= 1
    for seed in (0, 1):
        for name in ("episodes.csv", "evals.csv"):
            a = pd.read_csv(reference / f"seed{seed}" / name).drop(columns="wall_time")
            b = pd.read_csv(out / f"seed{seed}" / name).drop(columns="wall_time")
            pd.testing.assert_frame_equal(a, b)
