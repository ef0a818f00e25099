"""Gymnasium wrappers named by task cards."""

from __future__ import annotations

import gymnasium as gym


class RawReward(gym.Wrapper):
    """Record the environment's own reward in ``info["reward_raw"]`` before any shaping."""

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        info["reward_raw"] = float(reward)
        return obs, reward, terminated, truncated, info


class FallReward(gym.Wrapper):
    """Replace the fall reward (paper §V-D: BipedalWalker's −100) by `replacement`.

    A fall is ``terminated and reward == fall_reward``: the walker env overwrites the step reward
    with −100 when the hull touches the ground or the walker leaves the terrain. Only the training
    reward changes; ``info["reward_raw"]`` (set by RawReward underneath) keeps the original.
    """

    def __init__(self, env: gym.Env, fall_reward: float = -100.0, replacement: float = -1.0):
        super().__init__(env)
        self.fall_reward = float(fall_reward)
        self.replacement = float(replacement)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        fell = bool(terminated) and float(reward) == self.fall_reward
        info["fell"] = fell
        return obs, (self.replacement if fell else reward), terminated, truncated, info


WRAPPERS = {"fall_reward": FallReward}
"""Wrapper names a task card may use."""
