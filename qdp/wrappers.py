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


class FreshWorld(gym.Wrapper):
    """Give a Box2D env a new physics world at every reset, so that an episode depends only on its reset seed and
    its actions.

    gymnasium's BipedalWalker builds one ``b2World`` in ``__init__`` and reuses it for every episode; the world's
    history (its broad-phase tree, the order of its contacts) changes the float results of later episodes
    (measured: a hardcore checkpoint's current episode replayed on a new env missed on 2 of 5 envs, by 0.01 after
    one step). The resume replays the current episode only (qdp.engine.envs), so it needs episodes without
    history. LunarLander already makes its world in ``reset``; the wrapper changes nothing there.
    """

    def __init__(self, env: gym.Env):
        super().__init__(env)
        inner = env.unwrapped
        if not (hasattr(inner, "_destroy") and hasattr(inner, "world")):
            raise TypeError(f"FreshWorld needs a gymnasium Box2D env with _destroy() and world, got {inner!r}")

    def reset(self, **kwargs):
        import Box2D

        inner = self.env.unwrapped
        inner._destroy()  # the old world's bodies go with it; the env's own reset finds nothing left to destroy
        inner.world = Box2D.b2World(gravity=inner.world.gravity)
        return self.env.reset(**kwargs)


def needs_fresh_world(env: gym.Env) -> bool:
    """Does `env` keep a Box2D world across episodes (any gymnasium Box2D env; harmless where it does not)?"""
    world = getattr(env.unwrapped, "world", None)
    return world is not None and type(world).__module__.startswith("Box2D")


WRAPPERS = {"fall_reward": FallReward}
"""Wrapper names a task card may use."""
