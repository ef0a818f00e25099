"""Shared fixtures: tiny configs and a stand-in advisor policy per task."""

import struct
from pathlib import Path

import pytest
import torch

from qdp.engine.networks import Actor
from qdp.engine.policy_io import actor_state, save_policy
from qdp.tasks import env_dims, get_card

EAGER = {"td3.compile": False, "td3.hidden_dtype": "float32"}
"""The eager float32 path (bit-for-bit reproducible; no compiling): plumbing tests run on it, and
tests/test_compiled_update.py checks that the fast default computes the same."""
TINY = {"td3.hidden": 32, "td3.batch_size": 32, "td3.learning_starts_episodes": 0.25, "eval_episodes": 1,
        "eval_every": 0, **EAGER}
"""Settings that keep an engine run to seconds (on the eager path: torch.compile costs ~40 s a process)."""


def png_bytes(width: int, height: int = 100) -> bytes:
    """The first bytes of a PNG of that many pixels (all the report reads of a figure: its width)."""
    return b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + b"IHDR" + struct.pack(">II", width, height) + bytes(5)


def png_header(path: Path, width: int, height: int = 100) -> Path:
    """A file that begins as a PNG of that many pixels (png_bytes)."""
    path.write_bytes(png_bytes(width, height))
    return path


def make_policy_file(path: Path, task: str, seed: int = 123, hidden: int = 32) -> Path:
    """An untrained actor saved as a policy file: a stand-in advisor for plumbing tests."""
    obs_dim, act_dim = env_dims(get_card(task))
    actor = Actor(obs_dim, act_dim, hidden, [torch.Generator().manual_seed(seed)])
    save_policy(path, actor_state(actor, 0), task, obs_dim, act_dim, hidden)
    return path


@pytest.fixture
def policy_file(tmp_path):
    return lambda task: make_policy_file(tmp_path / f"{task}_advisor.pt", task)


def full_and_resumed(root: Path, config, card, stop: int, expert: Path | None = None) -> tuple[Path, Path]:
    """Train `config` on `card` under root/full, and under root/cut stopped (checkpointed) at the first episode end
    at or past step `stop`, then resumed to the end: the two run folders, whose logs a resume must make equal."""
    from qdp.engine.train import Interrupted, Trainer

    def run(out, stop=None):
        trainer = Trainer(config, card, root / out, expert=expert)
        if stop is not None:
            trainer.on_episode = lambda t, k, row: setattr(t, "_stop", t.step >= stop)
        try:
            trainer.run()
        finally:
            trainer.close()

    run("full")
    with pytest.raises(Interrupted):
        run("cut", stop=stop)
    run("cut")
    return root / "full", root / "cut"
