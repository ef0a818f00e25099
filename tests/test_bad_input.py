"""Bad input and faults at the command line, one row each: a non-zero exit, one line that names the
problem, no traceback, and nothing already written changed (issue 18; the workflow's config files are
in test_workflow.py, the resume and log cases in test_engine.py)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import make_policy_file

TRAIN = ["train", "--task", "pendulum", "--method", "qdp-hrl", "--total-steps", "300"]
SMALL = ["--set", "td3.hidden=16", "td3.compile=false", "td3.hidden_dtype=float32"]


def qdp(*args, cwd=None, env=None, limit_kib=None):
    argv = [sys.executable, "-m", "qdp.cli", *map(str, args)]
    if limit_kib:  # a file-size limit: writes past it fail with EFBIG (Python ignores SIGXFSZ)
        argv = ["bash", "-c", f"ulimit -f {limit_kib}; exec \"$@\"", "bash", *argv]
    return subprocess.run(argv, capture_output=True, text=True, cwd=cwd, timeout=300, env=env)


def check_error(result, *fragments):
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr, result.stderr
    line = result.stderr.strip().splitlines()[-1]
    for fragment in fragments:
        assert fragment in line, line


def snapshot(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in root.rglob("*") if p.is_file()}


def _completed(tmp, *sets):
    """A completed td3 run in tmp/done (returns the train arguments with `sets` added)."""
    args = ["train", "--task", "pendulum", "--method", "td3", "--total-steps", "250", "--out", tmp / "done", *SMALL]
    assert qdp(*args).returncode == 0
    return [*args, *sets]


def _completed_qdp(tmp, other_expert):
    """A completed qdp-hrl run in tmp/done with the shipped expert, then the same command with another expert file."""
    args = ["train", "--task", "pendulum", "--method", "qdp-hrl", "--total-steps", "250", "--out", tmp / "done", *SMALL]
    assert qdp(*args).returncode == 0
    return [*args[:-len(SMALL)], "--expert", other_expert, *SMALL]


def _afile(tmp):
    (tmp / "afile").write_text("keep me")
    return tmp / "afile"


def _corrupt(tmp):
    (tmp / "bad.pt").write_bytes(b"this is not a checkpoint")
    return tmp / "bad.pt"


def _corrupt_checkpoint(tmp):
    """A run folder whose checkpoint is damaged (as after a crash of the disk, not of the trainer)."""
    state = tmp / "o" / ".partial-s0" / "state.pt"
    state.parent.mkdir(parents=True)
    state.write_bytes(b"\x00" * 100)
    return ["train", "--task", "pendulum", "--method", "td3", "--total-steps", 300, "--out", tmp / "o", *SMALL]


def _policy_without_dims(tmp):
    import torch

    path = make_policy_file(tmp / "nodims.pt", "pendulum")
    data = torch.load(path, weights_only=True)
    del data["obs_dim"]
    torch.save(data, path)
    return path


def _study_with_binary_episodes(tmp):
    """A one-cell study whose published episodes.csv is binary (a disk fault, a stray copy)."""
    cell = tmp / "results" / "probe" / "pendulum" / "td3" / "seed0"
    cell.mkdir(parents=True)
    (cell / "episodes.csv").write_bytes(b"\xff\xfe\x00episode,step\n\x80\x81")
    return _write(tmp / "s.yaml", "name: probe\ntasks: [pendulum]\nmethods: [td3]\nseeds: [0]\n")


def _run_with_malformed_record(tmp):
    """A run folder whose published seed is whole but whose own config.json is cut short."""
    out = tmp / "o"
    (out / "seed0").mkdir(parents=True)
    record = '{"config": {"task": "pendulum", "seeds": [0], "advice": {"advisor": "expert", "gate": "qdp", ' \
             '"return_gate": null}}}'
    (out / "seed0" / "config.json").write_text(record)
    (out / "seed0" / "episodes.csv").write_text("episode,step\n1,200\n")
    (out / "config.json").write_text(record[:40])
    return out


def _write(path, text):
    path.write_text(text)
    return path


def _binary_advice_log(tmp):
    (tmp / "advice_log.csv").write_bytes(b"\xff\xfe\x00garbage\x81\n")
    return tmp / "advice_log.csv"


def _policy(tmp, task="pendulum"):
    return make_policy_file(tmp / f"{task}.pt", task)


CASES = {
    "unknown task": (lambda t: ["train", "--task", "pendlum", "--method", "td3", "--total-steps", 10, "--out", t / "o"],
                     ["unknown task 'pendlum'", "pendulum", "lunarlander"]),
    "unknown method": (lambda t: ["train", "--task", "pendulum", "--method", "qdp", "--total-steps", 10, "--out",
                                  t / "o"], ["unknown method 'qdp'", "qdp-hrl"]),
    "mistyped key": (lambda t: [*TRAIN, "--out", t / "o", "--set", "advice.queue_lenght=3"],
                     ["unknown config key 'advice.queue_lenght'"]),
    "wrong type": (lambda t: [*TRAIN, "--out", t / "o", "--set", "td3.gamma=high"], ["'td3.gamma' expects float"]),
    "negative learning rate": (lambda t: [*TRAIN, "--out", t / "o", "--set", "td3.actor_lr=-1"],
                               ["'td3.actor_lr' must be > 0"]),
    "zero hidden": (lambda t: [*TRAIN, "--out", t / "o", "--set", "td3.hidden=0"], ["'td3.hidden' must be > 0"]),
    "zero buffer": (lambda t: [*TRAIN, "--out", t / "o", "--set", "td3.buffer_size=0"],
                    ["'td3.buffer_size' must be > 0"]),
    "negative threads": (lambda t: [*TRAIN, "--out", t / "o", "--set", "threads=-1"], ["'threads' must be >= 0"]),
    "unknown device": (lambda t: [*TRAIN, "--out", t / "o", "--device", "foo"], ["device 'foo' is not a torch device"]),
    "cuda without a GPU": (lambda t: [*TRAIN, "--out", t / "o", "--device", "cuda:9"], ["device 'cuda:9'"]),
    "checkpoint every 0": (lambda t: [*TRAIN, "--out", t / "o", "--checkpoint-every", 0],
                           ["--checkpoint-every must be > 0"]),
    "checkpoint every < 0": (lambda t: [*TRAIN, "--out", t / "o", "--checkpoint-every", -5],
                             ["--checkpoint-every must be > 0"]),
    "--set method": (lambda t: [*TRAIN, "--out", t / "o", "--set", "method=td3"],
                     ["--set method=... conflicts with --method"]),
    "--set seeds": (lambda t: [*TRAIN, "--out", t / "o", "--set", "seeds=3"],
                    ["--set seeds=... conflicts with --seeds"]),
    "--out is a file": (lambda t: [*TRAIN, "--out", _afile(t)], ["is a file, not a folder"]),
    "--out under a file": (lambda t: [*TRAIN, "--out", _afile(t) / "sub"], ["is a file, not a folder"]),
    "missing expert": (lambda t: [*TRAIN, "--out", t / "o", "--expert", t / "nope.pt"],
                       ["nope.pt", "does not exist", "qdp pretrain --task pendulum"]),
    "expert is a folder": (lambda t: [*TRAIN, "--out", t / "o", "--expert", t], ["is a folder"]),
    "corrupt expert": (lambda t: [*TRAIN, "--out", t / "o", "--expert", _corrupt(t)], ["bad.pt", "corrupt"]),
    "expert of another task": (lambda t: [*TRAIN, "--out", t / "o", "--expert", _policy(t, "lunarlander")],
                               ["obs/action sizes 8/2", "task 'pendulum' has 3/1"]),
    "corrupt checkpoint": (_corrupt_checkpoint, ["state.pt is unreadable", "delete it to start over"]),
    "completed run, other expert": (lambda t: _completed_qdp(t, _policy(t)),
                                    ["completed run advised by another expert file", "--force"]),
    "completed run, other config": (lambda t: _completed(t, "td3.gamma=0.9"),
                                    ["completed run of another config", "td3.gamma", "--force"]),
    "evaluate 0 episodes": (lambda t: ["evaluate", "--task", "pendulum", "--policy", _policy(t), "--episodes", 0],
                            ["--episodes must be > 0"]),
    "evaluate negative seed": (lambda t: ["evaluate", "--task", "pendulum", "--policy", _policy(t), "--seed", -5],
                               ["--seed must be >= 0"]),
    "evaluate --json folder": (lambda t: ["evaluate", "--task", "pendulum", "--policy", _policy(t), "--json", t],
                               ["is a folder"]),
    "status of a missing study": (lambda t: ["status", t / "nope.yaml"], ["no study config at"]),
    "rliable export without --out": (lambda t: ["export", t], ["the rliable export needs the file to write"]),
    # issue 33: tracebacks and silent acceptances of round three, each one line now
    "huge buffer": (lambda t: ["train", "--task", "pendulum", "--method", "td3", "--total-steps", 10**15, "--out",
                               t / "o", *SMALL, "td3.buffer_size=1000000000000000"],
                    ["needs about", "GiB for its tensors", "'td3.buffer_size'"]),
    "huge hidden": (lambda t: [*TRAIN, "--out", t / "o", "--set", "td3.hidden=10000000"],
                    ["GiB for its tensors", "'td3.hidden'"]),
    "huge queue": (lambda t: [*TRAIN, "--out", t / "o", "--set", "advice.queue_len=100000000000000"],
                   ["GiB for its tensors", "'advice.queue_len'"]),
    "delay past an episode": (lambda t: [*TRAIN, "--out", t / "o", "--set", "advice.advisor_delay=100000"],
                              ["'advice.advisor_delay' (100000) must be shorter than an episode (200 steps"]),
    "buffer shorter than an episode": (lambda t: [*TRAIN, "--out", t / "o", *SMALL, "td3.buffer_size=50",
                                                  "td3.batch_size=16"],
                                       ["'td3.buffer_size' (50) must hold at least one episode"]),
    "batch larger than the buffer": (lambda t: [*TRAIN, "--out", t / "o", "--set", "td3.buffer_size=400",
                                                "td3.batch_size=500"],
                                     ["'td3.batch_size' (500) must be <= td3.buffer_size (400)"]),
    "int key to inf": (lambda t: [*TRAIN, "--out", t / "o", "--set", "td3.hidden=inf"], ["'td3.hidden' expects int"]),
    "int key to a non-integer": (lambda t: [*TRAIN, "--out", t / "o", "--set", "td3.batch_size=4.75e1"],
                                 ["'td3.batch_size' expects int, got '4.75e1'"]),
    "int key to 1e400": (lambda t: [*TRAIN, "--out", t / "o", "--set", "td3.batch_size=1e400"],
                         ["'td3.batch_size' expects int"]),
    "learning start inf": (lambda t: [*TRAIN, "--out", t / "o", "--set", "td3.learning_starts_episodes=inf"],
                           ["'td3.learning_starts_episodes' must be a finite number"]),
    "return gate nan": (lambda t: [*TRAIN, "--out", t / "o", "--set", "advice.return_gate=nan"],
                        ["'advice.return_gate' must be a finite number"]),
    "min gap inf": (lambda t: [*TRAIN, "--out", t / "o", "--set", "advice.advice_min_gap=inf"],
                    ["'advice.advice_min_gap' must be a finite number"]),
    "huge threads": (lambda t: [*TRAIN, "--out", t / "o", "--set", "threads=100000"], ["'threads' must be <= 1024"]),
    "meta device": (lambda t: [*TRAIN, "--out", t / "o", "--device", "meta"], ["device 'meta' holds no data"]),
    "negative seed": (lambda t: [*TRAIN, "--out", t / "o", "--seeds", "-1"], ["'seeds' must be >= 0"]),
    "empty --out": (lambda t: [*TRAIN, "--out", ""], ["--out is empty"]),
    "--set key twice": (lambda t: [*TRAIN, "--out", t / "o", "--set", "td3.tau=0.01", "td3.tau=0.02"],
                        ["--set gives 'td3.tau' twice"]),
    "evaluate --json under a file": (lambda t: ["evaluate", "--task", "pendulum", "--policy", _policy(t), "--json",
                                                _afile(t) / "out.json"], ["is a file, not a folder"]),
    "status -j 0": (lambda t: ["status", "config/ci.yaml", "-j", 0], ["-j must be >= 1"]),
    "bench --seeds 0": (lambda t: ["bench", "--seeds", 0], ["--seeds are the seed counts E", ">= 1"]),
    "bench --device nosuch": (lambda t: ["bench", "--device", "nosuch"], ["device 'nosuch' is not a torch device"]),
    "bench --json folder": (lambda t: ["bench", "--json", t], ["is a folder"]),
    "bench --method typo": (lambda t: ["bench", "--method", "td3", "qdp-hlr"], ["unknown method 'qdp-hlr'", "qdp-hrl"]),
    "bench --threads 0": (lambda t: ["bench", "--threads", 0], ["--threads must be >= 1"]),
    "bench --whole-process --steps 0": (lambda t: ["bench", "--whole-process", "--steps", 0],
                                        ["--steps must be >= 1"]),
    "status of an episodes.csv not UTF-8": (lambda t: ["status", _study_with_binary_episodes(t)],
                                            ["seed0/episodes.csv is not a text CSV file (not UTF-8)"]),
    "cost of a run whose own record is malformed": (lambda t: ["cost", _run_with_malformed_record(t)],
                                                    ["o/config.json is not a run record"]),
    "status of malformed YAML": (lambda t: ["status", _write(t / "s.yaml", "tasks: [pendulum\nmethods: x")],
                                 ["s.yaml is not valid YAML"]),
    "status with seed_group 0": (lambda t: ["status", _write(t / "s.yaml", "tasks: [pendulum]\nmethods: [td3]\n"
                                                          "seeds: [0]\nseed_group: 0\n")],
                                 ["'seed_group' must be an integer >= 1"]),
    "pretrain --eval-episodes 0": (lambda t: ["pretrain", "--task", "pendulum", "--total-steps", 300, "--out", t / "o",
                                              "--eval-episodes", 0], ["--eval-episodes must be >= 1"]),
    "pretrain that completes no episode": (lambda t: ["pretrain", "--task", "pendulum", "--total-steps", 50, "--out",
                                                      t / "o", "--set", "td3.hidden=16", "td3.compile=false",
                                                      "td3.hidden_dtype=float32"],
                                           ["pretraining of 'pendulum' completed no episode; raise --total-steps"]),
    "expert without obs_dim": (lambda t: [*TRAIN, "--out", t / "o", "--expert", _policy_without_dims(t)],
                               ["nodims.pt lacks obs_dim"]),
    "evaluate a policy without obs_dim": (lambda t: ["evaluate", "--task", "pendulum", "--policy",
                                                     _policy_without_dims(t)], ["nodims.pt lacks obs_dim"]),
    "advice log not UTF-8": (lambda t: ["train", "--task", "pendulum", "--method", "qdp-hrl", "--total-steps", 300,
                                        "--out", t / "o", *SMALL, "advice.advisor=clone",
                                        f"advice.advice_log={_binary_advice_log(t)}"],
                             ["advice_log.csv is not a text CSV file"]),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_input_is_one_line_and_changes_nothing(tmp_path, case):
    make_args, fragments = CASES[case]
    args = make_args(tmp_path)
    before = snapshot(tmp_path)
    check_error(qdp(*args, cwd=tmp_path), *fragments)
    after = snapshot(tmp_path)
    assert {k: after.get(k) for k in before} == before  # nothing that existed was changed or removed
    assert not [k for k in after if k not in before and not k.startswith("o/")], "wrote outside --out"


def test_unwritable_out(tmp_path, monkeypatch, capsys):
    from qdp.cli import main

    # in-process: root (CI) may write into any folder, so the permission answer is simulated
    monkeypatch.setattr(os, "access", lambda path, mode: False)
    assert main([*map(str, TRAIN), "--out", str(tmp_path / "o")]) == 2
    assert "is not writable" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_a_file_size_limit_is_named_in_one_line(tmp_path):
    # the first checkpoint (2x256 networks, their targets and Adam moments: ~3 MB) exceeds 200 KiB
    out = tmp_path / "o"
    result = qdp("train", "--task", "pendulum", "--method", "td3", "--total-steps", 400, "--out", out,
                 "--checkpoint-every", 300, "--set", "td3.learning_starts_episodes=5", "td3.compile=false",
                 limit_kib=200)
    check_error(result, "could not write", "state.pt", "file-size limit")
    assert not list(out.rglob("*.tmp"))  # no temporary file left behind
