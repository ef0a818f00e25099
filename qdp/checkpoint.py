"""A training run's checkpoint: everything needed to continue it as if it had never stopped.

Saved: networks and optimisers, both buffers (B up to its fill), every random stream's generator
state and undrawn chunk, the query queue, R_episode and the episode counters, and each log's byte
length. Resuming truncates the logs to those lengths and brings every env back to its state by
resetting it with the episode's seed and replaying the episode's actions from B (then checks the
observation), so a resumed run writes the same episodes.csv as an uninterrupted one.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import torch

from qdp.config import ConfigError, config_differences, to_dict
from qdp.policy_io import atomic_torch_save
from qdp.rng import reset_seed
from qdp.tasks import make_env

if TYPE_CHECKING:
    from qdp.train import Trainer

BUFFER_FIELDS = ("obs", "next_obs", "act", "rew", "term")
ADVICE_FIELDS = ("obs", "act", "ptr", "size")
HOST_FIELDS = ("r_episode", "episode", "episode_start", "ep_return", "ep_raw", "advice_total", "queries_total")
COUNTERS = ("asked", "advised", "rejected", "abstained", "dis_sum")
"""The trainer's per-episode device counters (E,), zeroed when a seed's episode ends."""


def save(trainer: Trainer, path: Path) -> None:
    """Write the trainer's state to `path` atomically (temp file + rename)."""
    buffer, human = trainer.buffer, trainer.human
    size = buffer.size
    for log in trainer.episode_logs + trainer.eval_logs:
        log.sync()  # the sizes recorded below must be on disk before the checkpoint that names them
    state = {
        "config": to_dict(trainer.config), "step": trainer.step, "wall_offset": trainer.wall_offset,
        "learner": trainer.learner.state_dict(),
        "buffer": {k: getattr(buffer, k)[:, :size].clone() for k in BUFFER_FIELDS} | {"ptr": buffer.ptr, "size": size},
        "human": None if human is None else {k: getattr(human, k).clone() for k in ADVICE_FIELDS},
        "streams": {k: s.state_dict() for k, s in trainer.streams.items()},
        "queue": trainer.queue.clone(), "obs": trainer.obs.copy(),
        "host": {k: getattr(trainer, k).copy() for k in HOST_FIELDS},
        "counters": {n: getattr(trainer, n).clone() for n in COUNTERS},
        "logs": [[log.size() for log in trainer.episode_logs], [log.size() for log in trainer.eval_logs]],
    }
    atomic_torch_save(state, path)


def load(trainer: Trainer, path: Path) -> None:
    """Restore the trainer from `path`; a checkpoint of another config or an unreadable file is a ConfigError."""
    try:
        state = torch.load(path, map_location=trainer.device, weights_only=False)
    except Exception as err:
        raise ConfigError(f"checkpoint {path} is unreadable ({type(err).__name__}); delete it to start over") from None
    diff = config_differences(state["config"], to_dict(trainer.config))
    if diff:
        raise ConfigError(f"checkpoint {path} belongs to a run with a different config (differs in: "
                          f"{', '.join(diff)}); use another --out or delete {trainer.partial}")
    logs = trainer.episode_logs + trainer.eval_logs
    short = [f"{log.path} ({log.size()} < {size} bytes)" for log, size in zip(logs, sum(state["logs"], []))
             if log.size() < size]
    if short:  # rows the checkpoint counts are gone: resuming would log episodes that are not there
        raise ConfigError(f"checkpoint {path} records more log rows than {', '.join(short)} holds; the logs "
                          f"were cut after the checkpoint was written: delete {trainer.partial} to start over")
    trainer.step, trainer.wall_offset = state["step"], state["wall_offset"]
    trainer.learner.load_state_dict(state["learner"])
    buffer, size = trainer.buffer, state["buffer"]["size"]
    for k in BUFFER_FIELDS:
        getattr(buffer, k)[:, :size] = state["buffer"][k]
    buffer.ptr, buffer.size = state["buffer"]["ptr"], size
    if trainer.human is not None:
        for k in ADVICE_FIELDS:
            setattr(trainer.human, k, state["human"][k])
    for k, s in trainer.streams.items():
        s.load_state_dict(state["streams"][k])
    trainer.queue = state["queue"]
    for k, v in (state["host"] | state["counters"]).items():
        setattr(trainer, k, v)
    for logs, sizes in zip((trainer.episode_logs, trainer.eval_logs), state["logs"]):
        for log, size_bytes in zip(logs, sizes):
            log.truncate_to(size_bytes)
    trainer.obs = replay_current_episodes(trainer, state["obs"])


def replay_current_episodes(trainer: Trainer, expected_obs: np.ndarray) -> np.ndarray:
    """Bring each env back to the checkpointed state.

    A Box2D env keeps one physics world for all its episodes, and the world's history (its broad-phase tree,
    the order of its contacts) changes the float results of later episodes: replaying only the current episode
    can miss the checkpointed observation, and where it hits, later episodes still drift from the uninterrupted
    run's. So while B holds every step of the run, each env is replaced by a new one and replayed from the run's
    first step, which rebuilds its history exactly; once B has wrapped, the current episode is replayed
    (reset with the episode's seed, then its actions).
    """
    obs_now = np.zeros_like(expected_obs)
    buffer = trainer.buffer
    for k, (seed, env) in enumerate(zip(trainer.config.seeds, trainer.envs)):
        if buffer.size == trainer.step:
            env.close()  # the replay needs a world with no history: a new env
            env = trainer.envs[k] = make_env(trainer.card)
            obs = replay_whole_run(env, seed, buffer.act[k].cpu().numpy(), trainer.step, int(trainer.episode[k]))
        else:
            obs, _ = env.reset(seed=reset_seed(seed, int(trainer.episode[k])))
            for j in range(int(trainer.episode_start[k]), trainer.step):
                obs, *_ = env.step(buffer.act[k, j % buffer.capacity].cpu().numpy())
        obs_now[k] = obs
    if not np.allclose(obs_now, expected_obs, atol=1e-5):
        raise ConfigError("resume failed: replaying the current episodes did not reproduce the checkpointed "
                          f"observations (the env is not deterministic here); delete {trainer.partial} to start over")
    return expected_obs.astype(np.float32)


def replay_whole_run(env, seed: int, actions: np.ndarray, steps: int, episode: int) -> np.ndarray:
    """Replay one env's `steps` actions from its first episode, resetting as the run did; the last observation
    (NaN when the replay's episodes do not line up with the run's, so the caller's check fails)."""
    obs, _ = env.reset(seed=reset_seed(seed, 0))
    n = 0
    for j in range(steps):
        obs, _, terminated, truncated, _ = env.step(actions[j])
        if terminated or truncated:
            n += 1
            obs, _ = env.reset(seed=reset_seed(seed, n))
    return obs if n == episode else np.full_like(obs, np.nan)
