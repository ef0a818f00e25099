"""A run stops at the first NaN or Inf, with a message naming the seed(s), the step and the quantity.

Each check reads host arrays the loop already has (no extra device sync), except `check_parameters`, which
the loop calls only at checkpoints and at the end.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch


class NonFinite(Exception):
    """A NaN or Inf appeared; the message names the seed, step and quantity."""


def _bad_rows(values: np.ndarray, seeds: tuple[int, ...]) -> list[int]:
    return [seeds[k] for k in np.flatnonzero(~np.isfinite(values).all(axis=1))]


def check_action(action: np.ndarray, seeds: tuple[int, ...], step: int, partial: Path) -> None:
    """action (E, act_dim), checked before the env turns a non-finite one into a "bad observation"."""
    if not np.isfinite(action).all():
        raise NonFinite(f"seed(s) {_bad_rows(action, seeds)}, step {step}: non-finite action from the actor (the "
                        f"networks diverged: lower td3.actor_lr / td3.critic_lr); the last good checkpoint is in "
                        f"{partial}")


def check_observation(obs: np.ndarray, seeds: tuple[int, ...], step: int) -> None:
    """obs (E, obs_dim) as the envs returned it."""
    if not np.isfinite(obs).all():
        raise NonFinite(f"seed(s) {_bad_rows(obs, seeds)}, step {step}: non-finite observation from the env")


def check_episode(seed: int, step: int, episode_return: float, td_loss: float, partial: Path) -> None:
    """An ended episode's return and the critic's last TD loss of that seed."""
    if not np.isfinite(episode_return):
        raise NonFinite(f"seed {seed}, step {step}: episode return is {episode_return}")
    if not np.isfinite(td_loss):
        raise NonFinite(f"seed {seed}, step {step}: critic TD loss is {td_loss}; the last good checkpoint is in "
                        f"{partial}")


def check_parameters(learner, seeds: tuple[int, ...], step: int, partial: Path) -> None:
    """Every actor and critic parameter (the learner's modules are grouped by seed; the critic has two per seed)."""
    for name, module, per_seed in (("actor", learner.actor, 1), ("critic", learner.critic, 2)):
        for p in module.parameters():
            bad = ~torch.isfinite(p.detach()).flatten(1).all(dim=1)
            if bad.any():
                groups = torch.nonzero(bad).flatten().tolist()
                bad_seeds = sorted({seeds[g // per_seed] for g in groups})
                raise NonFinite(f"seed(s) {bad_seeds}, step {step}: non-finite {name} parameters; the last good "
                                f"checkpoint is in {partial}")
