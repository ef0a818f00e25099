"""The host side of a run: one env copy per seed, stepped one after another (the loop's only loop over seeds)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from qdp.engine.rng import reset_seed
from qdp.errors import ConfigError
from qdp.tasks import TaskCard, make_env


def training_render_mode(advisor: str) -> str | None:
    """The render mode of a training run's envs: frames where a person advises (and in their replay: rendering adds
    LunarLander's particles, so a replay must render as the session did), none otherwise."""
    return "rgb_array" if advisor in ("human", "replay") else None


class EnvGroup:
    """E envs of one card. `obs` (E, obs_dim) float32 is every env's current observation."""

    def __init__(self, card: TaskCard, seeds: tuple[int, ...], render_mode: str | None = None):
        self.seeds = seeds
        self.envs = [make_env(card, render_mode) for _ in seeds]
        self.obs_dim = int(np.prod(self.envs[0].observation_space.shape))
        self.act_dim = int(np.prod(self.envs[0].action_space.shape))
        E = len(seeds)
        self.obs = np.zeros((E, self.obs_dim), dtype=np.float32)
        self._next = np.zeros_like(self.obs)
        self._reward = np.zeros(E, dtype=np.float32)
        self._terminated = np.zeros(E, dtype=np.float32)
        self.render_fps = float(self.envs[0].unwrapped.metadata.get("render_fps") or 30)
        """The env's own render rate (gymnasium metadata), frames per second."""

    def reset(self, k: int, episode: int) -> None:
        """Start episode `episode` (0-based) of seed index k, with its derived reset seed."""
        self.obs[k] = self.envs[k].reset(seed=reset_seed(self.seeds[k], episode))[0]

    def step(self, action: np.ndarray, book) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[int]]:
        """Step env k with action[k] (E, act_dim); the rewards go into the episode book's returns.

        Returns next observations (E, obs_dim), rewards (E,), terminated (E,) as float (host arrays, reused on
        the next call) and the indices whose episode ended. `obs` becomes the next observations; the caller
        resets the envs whose episode ended.
        """
        done = []
        for k, env in enumerate(self.envs):
            o2, r, terminated, truncated, info = env.step(action[k])
            self._next[k], self._reward[k], self._terminated[k] = o2, r, float(terminated)
            book.ep_return[k] += r
            book.ep_raw[k] += info["reward_raw"]
            if terminated or truncated:
                done.append(k)
        self.obs = self._next.copy()
        return self._next, self._reward, self._terminated, done

    def replay_episode(self, k: int, episode: int, actions: np.ndarray):
        """Reset env k into episode `episode` and step it with `actions` (steps, act_dim) float32; yields each step's
        (obs, next_obs, reward, terminated) as the training loop stores them in B (float32), and leaves `obs[k]` at
        the last observation."""
        self.reset(k, episode)
        obs = self.obs[k].copy()
        for action in actions:
            o2, r, terminated, _, _ = self.envs[k].step(action)
            next_obs = np.asarray(o2, dtype=np.float32)
            yield obs, next_obs, np.float32(r), np.float32(terminated)
            obs = next_obs
        self.obs[k] = obs

    def restore(self, episode: np.ndarray, episode_start: np.ndarray, step: int, actions: torch.Tensor,
                expected_obs: np.ndarray, where: Path) -> None:
        """Bring each env back to a checkpointed state: reset it with the episode's seed and replay the episode's
        actions (B's `act`, a ring of actions.shape[1] slots); the result must equal `expected_obs`."""
        capacity = actions.shape[1]
        for k in range(len(self.envs)):
            steps = np.arange(int(episode_start[k]), step) % capacity
            for _ in self.replay_episode(k, int(episode[k]), actions[k].cpu().numpy()[steps]):
                pass
        if not np.allclose(self.obs, expected_obs, atol=1e-5):
            raise ConfigError("resume failed: replaying the current episodes did not reproduce the checkpointed "
                              f"observations (the env is not deterministic here); delete {where} to start over")

    def close(self) -> None:
        for env in self.envs:
            env.close()
