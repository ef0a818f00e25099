"""The command line with good input: training without a compiler, evaluate, help (bad input: test_bad_input.py)."""

import os
import subprocess
import sys

import pytest

from conftest import make_policy_file


def qdp(*args, cwd=None, env=None):
    return subprocess.run([sys.executable, "-m", "qdp.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=300, env=env)


def test_train_without_a_compiler_runs_eager_and_says_how_to_get_the_fast_path(tmp_path):
    # inductor looks for $CXX (else g++): a compiler that does not exist is a machine without one
    env = dict(os.environ, CXX="qdp-no-such-compiler")
    result = qdp("train", "--task", "pendulum", "--method", "td3", "--total-steps", "250", "--out", str(tmp_path),
                 "--set", "td3.hidden=16", "td3.batch_size=16", "td3.learning_starts_episodes=0.75", "eval_episodes=1",
                 env=env)
    assert result.returncode == 0, result.stderr
    lines = [line for line in result.stderr.splitlines() if "C++ compiler" in line]
    assert len(lines) == 1 and "qdp-no-such-compiler" in lines[0] and "apt-get install g++" in lines[0], lines
    assert (tmp_path / "seed0" / "episodes.csv").exists()


def test_evaluate_prints_mean_and_writes_json(tmp_path):
    policy = make_policy_file(tmp_path / "p.pt", "pendulum")
    result = qdp("evaluate", "--task", "pendulum", "--policy", str(policy), "--episodes", "2",
                 "--json", str(tmp_path / "e.json"))
    assert result.returncode == 0, result.stderr
    assert "±" in result.stdout and (tmp_path / "e.json").exists()


@pytest.mark.parametrize("command", ["train", "pretrain", "evaluate", "bench"])
def test_help_explains_each_command(command):
    result = qdp(command, "--help")
    assert result.returncode == 0 and "--task" in result.stdout
