"""Kill -9 at a random moment, rerun the same command: the logs equal an uninterrupted run's."""

import random
import signal
import subprocess
import sys
import time

import pandas as pd

from conftest import make_policy_file

ARGS = ["train", "--task", "pendulum", "--method", "qdp-hrl", "--seeds", "0", "1", "--total-steps", "1600",
        "--checkpoint-every", "250", "--set", "td3.hidden=32", "td3.batch_size=32", "td3.learning_starts_episodes=0.5",
        "eval_every=400", "eval_episodes=1", "threads=1", "td3.compile=false",
        "td3.hidden_dtype=float32"]


def command(out, expert):
    return [sys.executable, "-m", "qdp.cli", *ARGS, "--out", str(out), "--expert", str(expert)]


def test_kill_9_and_resume_gives_identical_logs(tmp_path):
    expert = make_policy_file(tmp_path / "expert.pt", "pendulum")
    reference = tmp_path / "reference"
    subprocess.run(command(reference, expert), check=True, capture_output=True, timeout=600)
    out = tmp_path / "killed"
    rng = random.Random()
    kills = 0
    for _ in range(3):  # kill up to three times, each at a random moment after the first checkpoint
        proc = subprocess.Popen(command(out, expert), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 120
        while not list(out.glob(".partial*/state.pt")) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(rng.uniform(0.0, 1.5))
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
