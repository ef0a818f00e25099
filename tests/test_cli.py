"""Bad input at the command line: one clear line, a non-zero exit, no traceback."""

import os
import subprocess
import sys

import pytest

from conftest import make_policy_file

TRAIN = ["train", "--task", "pendulum", "--method", "qdp-hrl", "--total-steps", "300"]


def qdp(*args, cwd=None, env=None):
    return subprocess.run([sys.executable, "-m", "qdp.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=300, env=env)


def check_error(result, *fragments):
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    line = result.stderr.strip().splitlines()[-1]
    for fragment in fragments:
        assert fragment in line, line


def test_unknown_task_lists_known(tmp_path):
    check_error(qdp("train", "--task", "pendlum", "--method", "td3", "--total-steps", "10", "--out", str(tmp_path)),
                "unknown task 'pendlum'", "pendulum", "lunarlander")


def test_unknown_method(tmp_path):
    check_error(qdp("train", "--task", "pendulum", "--method", "qdp", "--total-steps", "10", "--out", str(tmp_path)),
                "unknown method 'qdp'", "qdp-hrl")


def test_mistyped_set_key(tmp_path):
    check_error(qdp(*TRAIN, "--out", str(tmp_path), "--set", "advice.queue_lenght=3"),
                "unknown config key 'advice.queue_lenght'")


def test_wrong_value_type(tmp_path):
    check_error(qdp(*TRAIN, "--out", str(tmp_path), "--set", "td3.gamma=high"), "'td3.gamma' expects float")


def test_missing_expert_names_path_and_remedy(tmp_path):
    missing = tmp_path / "nope.pt"
    check_error(qdp(*TRAIN, "--out", str(tmp_path / "o"), "--expert", str(missing)),
                str(missing), "does not exist", "qdp pretrain --task pendulum")


def test_corrupt_expert(tmp_path):
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"this is not a checkpoint")
    check_error(qdp(*TRAIN, "--out", str(tmp_path / "o"), "--expert", str(bad)), str(bad), "corrupt")


def test_expert_of_another_task(tmp_path):
    other = make_policy_file(tmp_path / "lunar.pt", "lunarlander")
    check_error(qdp(*TRAIN, "--out", str(tmp_path / "o"), "--expert", str(other)),
                "obs/action sizes 8/2", "task 'pendulum' has 3/1")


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


def test_completed_run_of_another_config_is_refused_not_skipped(tmp_path):
    args = ["train", "--task", "pendulum", "--method", "td3", "--total-steps", "250", "--out", str(tmp_path / "o"),
            "--set", "td3.hidden=32", "td3.compile=false", "td3.hidden_dtype=float32"]
    assert qdp(*args).returncode == 0
    again = qdp(*args)
    assert again.returncode == 0 and "already holds a completed run" in again.stderr
    before = (tmp_path / "o" / "seed0" / "episodes.csv").read_bytes()
    check_error(qdp(*args, "td3.gamma=0.9"), "completed run of another config", "td3.gamma", "--force")
    assert (tmp_path / "o" / "seed0" / "episodes.csv").read_bytes() == before


@pytest.mark.parametrize("extra, fragments", [
    (["--checkpoint-every", "0"], ["--checkpoint-every must be > 0"]),
    (["--checkpoint-every", "-5"], ["--checkpoint-every must be > 0"]),
    (["--set", "method=td3"], ["--set method=... conflicts with --method"]),
    (["--set", "seeds=3"], ["--set seeds=... conflicts with --seeds"]),
])
def test_train_argument_conflicts_and_ranges(tmp_path, extra, fragments):
    check_error(qdp(*TRAIN, "--out", str(tmp_path / "o"), *extra), *fragments)


def test_out_that_is_a_file_or_unwritable(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("keep me")
    check_error(qdp(*TRAIN, "--out", str(afile)), "is a file, not a folder")
    check_error(qdp(*TRAIN, "--out", str(afile / "sub")), "is a file, not a folder")
    assert afile.read_text() == "keep me"
    if os.geteuid() != 0:  # root writes anywhere
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        check_error(qdp(*TRAIN, "--out", str(locked / "o")), "is not writable")


def test_expert_that_is_a_folder(tmp_path):
    check_error(qdp(*TRAIN, "--out", str(tmp_path / "o"), "--expert", str(tmp_path)), "is a folder")


@pytest.mark.parametrize("extra, fragment", [
    (["--episodes", "0"], "--episodes must be > 0"),
    (["--seed", "-5"], "--seed must be >= 0"),
    (["--json", "."], "is a folder"),
])
def test_evaluate_bad_arguments(tmp_path, extra, fragment):
    policy = make_policy_file(tmp_path / "p.pt", "pendulum")
    check_error(qdp("evaluate", "--task", "pendulum", "--policy", str(policy), *extra, cwd=tmp_path), fragment)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.pt"]  # nothing written


def test_a_file_size_limit_is_named_in_one_line(tmp_path):
    # the first checkpoint (2x256 networks, their targets and Adam moments: ~3 MB) exceeds 200 KiB: writing it fails
    out = tmp_path / "o"
    args = " ".join(["train", "--task", "pendulum", "--method", "td3", "--total-steps", "400", "--out", str(out),
                     "--checkpoint-every", "300", "--set", "td3.learning_starts_episodes=5",
                     "td3.compile=false"])
    result = subprocess.run(["bash", "-c", f"ulimit -f 200; exec {sys.executable} -m qdp.cli {args}"],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    line = result.stderr.strip().splitlines()[-1]
    assert "could not write" in line and "state.pt" in line and "file-size limit" in line, line
    assert not list(out.rglob("*.tmp"))  # no temporary file left behind
