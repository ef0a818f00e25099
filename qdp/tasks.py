"""Task cards (``envs/<task>.yaml``) and the environment they make.

A card names any Gymnasium environment with a Box action space plus the numbers the study needs
(success threshold, I_R, expert targets, budgets). Adding a task is adding a card.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
import numpy as np
import yaml

from qdp.errors import ConfigError
from qdp.files import ROOT
from qdp.wrappers import WRAPPERS, FreshWorld, RawReward, needs_fresh_world

_CARD_KEYS = {
    "id": str, "make": str, "kwargs": dict, "max_episode_steps": int, "success_threshold": (int, float),
    "return_gate": (int, float), "r_max": (int, float), "t_h": (int, float), "wrappers": list,
    "expert_target": (int, float), "subexpert_target": (int, float), "subexpert_level": (int, float),
    "budgets": dict, "human_controls": list, "human_quiet": list, "paper_episodes": int,
}
_CONTROL_KEYS = {"name": str, "minus": str, "plus": str, "rest": (int, float), "axis": int, "invert": bool,
                 "idle": list, "minus_label": str, "plus_label": str}
_REQUIRED = ("id", "make", "max_episode_steps", "success_threshold", "expert_target")


def cards_dir() -> Path:
    """Where task cards live: $QDP_ENVS, else ``envs/`` at the project root."""
    return Path(os.environ.get("QDP_ENVS", ROOT / "envs"))


@dataclass(frozen=True)
class TaskCard:
    """One task (docs/method.md §2)."""

    id: str
    """Task id, the card's file name."""
    make: str
    """Gymnasium id passed to gymnasium.make."""
    max_episode_steps: int
    """Time limit; reaching it truncates (and bootstraps)."""
    success_threshold: float
    """An episode succeeds when its raw return exceeds this."""
    return_gate: float
    """I_R of eq. 8: advice only while R_episode < I_R."""
    expert_target: float
    """Moving-average training return at which the expert checkpoint is taken."""
    subexpert_target: float | None
    """Moving-average training return at which the sub-optimal expert checkpoint is taken."""
    subexpert_level: float | None = None
    """Instead of a target: the sub-optimal expert sits this fraction of the way from the random
    policy's training return to the expert's (chosen after training, for tasks whose reachable level
    is unknown beforehand, e.g. BipedalWalker hardcore)."""
    kwargs: dict = field(default_factory=dict)
    """Keyword arguments for gymnasium.make."""
    wrappers: tuple = ()
    """Reward/observation wrappers, each a dict with `name` and its arguments."""
    budgets: dict = field(default_factory=dict)
    """Env steps per seed for each profile (ci, default, paper)."""
    paper_episodes: int | None = None
    """Training episodes the paper's figures span for this task, where the paper says (Pendulum 200, Walker2d 3500):
    a claim left undecided by a run at least this long is undecidable at the paper's budget, not "a longer budget"
    away. None where the paper does not say."""
    human_controls: tuple = ()
    """How a person advises (advice.advisor=human): one entry per action dimension with `name`, the keys that
    push it to -1 / +1 (`minus`, `plus`: pygame key names), its `rest` value with nothing held, and optionally a
    gamepad `axis` (with `invert`), the words for its two directions (`minus_label`, `plus_label`) and the
    values that do nothing (`idle: [low, high]`, shown "off"; not `off`, which YAML reads as false). Empty: a
    person can not advise this task."""
    human_quiet: tuple = ()
    """Observation indices: no prompt is shown to a person while any of them is > 0.5 (qdp.engine.advice.pacing)."""


def load_card(path: Path) -> TaskCard:
    """Read and validate one card; every problem names the file and the key."""
    try:
        raw = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise ConfigError(f"task card {path} is not valid YAML: {err}") from None
    if not isinstance(raw, dict):
        raise ConfigError(f"task card {path} must be a mapping")
    for key, value in raw.items():
        if key not in _CARD_KEYS:
            raise ConfigError(f"task card {path}: unknown key '{key}' (known: {', '.join(_CARD_KEYS)})")
        if not isinstance(value, _CARD_KEYS[key]) or isinstance(value, bool):
            raise ConfigError(f"task card {path}: key '{key}' has the wrong type ({type(value).__name__})")
    for key in _REQUIRED:
        if key not in raw:
            raise ConfigError(f"task card {path}: missing key '{key}'")
    if ("subexpert_target" in raw) == ("subexpert_level" in raw):
        raise ConfigError(f"task card {path}: give exactly one of 'subexpert_target' and 'subexpert_level'")
    if "subexpert_level" in raw and not 0.0 < raw["subexpert_level"] < 1.0:
        raise ConfigError(f"task card {path}: 'subexpert_level' must lie strictly between 0 and 1")
    if raw["id"] != path.stem:
        raise ConfigError(f"task card {path}: id '{raw['id']}' differs from the file name")
    if "return_gate" in raw:
        gate = float(raw["return_gate"])
    elif "r_max" in raw and "t_h" in raw:
        gate = float(raw["r_max"]) / float(raw["t_h"])
    else:
        raise ConfigError(f"task card {path}: needs 'return_gate' or both 'r_max' and 't_h'")
    wrappers = tuple(raw.get("wrappers", []))
    for spec in wrappers:
        if not isinstance(spec, dict) or spec.get("name") not in WRAPPERS:
            raise ConfigError(f"task card {path}: wrapper {spec!r} unknown (known: {', '.join(WRAPPERS)})")
    controls = tuple(raw.get("human_controls", []))
    for i, entry in enumerate(controls):
        bad = [k for k in entry if k not in _CONTROL_KEYS] if isinstance(entry, dict) else ["(not a mapping)"]
        if bad or not all(isinstance(entry[k], _CONTROL_KEYS[k]) for k in entry):
            raise ConfigError(f"task card {path}: human_controls[{i}] = {entry!r}: keys must be among "
                              f"{', '.join(_CONTROL_KEYS)} with their types")
    return TaskCard(
        id=raw["id"], make=raw["make"], max_episode_steps=raw["max_episode_steps"],
        success_threshold=float(raw["success_threshold"]), return_gate=gate,
        expert_target=float(raw["expert_target"]),
        subexpert_target=float(raw["subexpert_target"]) if "subexpert_target" in raw else None,
        subexpert_level=float(raw["subexpert_level"]) if "subexpert_level" in raw else None,
        kwargs=dict(raw.get("kwargs", {})), wrappers=wrappers, budgets=dict(raw.get("budgets", {})),
        human_controls=controls, human_quiet=tuple(int(i) for i in raw.get("human_quiet", [])),
        paper_episodes=raw.get("paper_episodes"),
    )


def known_tasks() -> list[str]:
    """Ids of every card in the cards folder."""
    return sorted(p.stem for p in cards_dir().glob("*.yaml"))


def get_card(task: str) -> TaskCard:
    """The card for `task`, or a ConfigError listing the known tasks."""
    path = cards_dir() / f"{task}.yaml"
    if not path.is_file():
        raise ConfigError(f"unknown task '{task}'; known tasks: {', '.join(known_tasks())}")
    return load_card(path)


def make_env(card: TaskCard, render_mode: str | None = None) -> gym.Env:
    """The card's env: raw-reward record, card wrappers, actions rescaled from [-1, 1] (render_mode: gymnasium's,
    e.g. "rgb_array" for a person's window; it does not change the dynamics).

    A Box2D env gets a new physics world at every reset (FreshWorld), so an episode depends only on its seed
    and actions. ``info["reward_raw"]`` always holds the environment's own reward; the returned reward is the
    training (shaped) reward.
    """
    try:
        env = gym.make(card.make, max_episode_steps=card.max_episode_steps, render_mode=render_mode, **card.kwargs)
    except gym.error.Error as err:
        raise ConfigError(f"task '{card.id}': gymnasium.make('{card.make}') failed: {err}") from None
    if not isinstance(env.action_space, gym.spaces.Box):
        raise ConfigError(f"task '{card.id}': action space must be Box, got {env.action_space}")
    if needs_fresh_world(env):
        env = FreshWorld(env)
    env = RawReward(env)
    for spec in card.wrappers:
        args = {k: v for k, v in spec.items() if k != "name"}
        env = WRAPPERS[spec["name"]](env, **args)
    low, high = env.action_space.low, env.action_space.high
    if not (np.all(low == -1.0) and np.all(high == 1.0)):
        ones = np.ones(env.action_space.shape, dtype=np.float32)
        env = gym.wrappers.RescaleAction(env, min_action=-ones, max_action=ones)
    return env


def env_dims(card: TaskCard) -> tuple[int, int]:
    """(observation size, action size) of the card's env."""
    env = make_env(card)
    dims = int(np.prod(env.observation_space.shape)), int(np.prod(env.action_space.shape))
    env.close()
    return dims
