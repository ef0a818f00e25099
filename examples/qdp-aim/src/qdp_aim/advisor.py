"""An advisor that answers with a Stable-Baselines3 policy (a `.zip` from `model.save`, e.g. RL-Zoo's), for the
off-policy algorithms whose actor squashes its output (TD3, DDPG, SAC) and, rescaled from its action space, any
other SB3 policy on a Box action space.

The file is `plugin.sb3.path`, else `qdp train --expert`. The policy runs on the run's device, batched over the
seeds, with no host sync: its deterministic action, in [-1, 1] of the model's own action space, is the harness's
normalised action (both map [-1, 1] linearly onto the env's bounds).
"""

from __future__ import annotations

from pathlib import Path

import torch

from qdp import Setting
from qdp.errors import ConfigError

ALGORITHMS = ("TD3", "SAC", "DDPG", "PPO", "A2C")


class SB3Advisor:
    """A Stable-Baselines3 policy file (`plugin.sb3.path`, else --expert)."""

    settings = {
        "path": Setting("", "the SB3 model's .zip (empty: the file qdp train --expert names)"),
        "algorithm": Setting("TD3", "the SB3 class that saved it", choices=ALGORITHMS),
    }
    expert_file = None  # it reads no experts/<task>/ file: the DAG pretrains nothing for it

    @classmethod
    def create(cls, context):
        import stable_baselines3

        path = Path(context.settings.path or context.expert or "")
        if not path.is_file():
            raise ConfigError(f"advisor sb3: no model file {str(path) or '(none given)'}; set plugin.sb3.path or "
                              "--expert to a Stable-Baselines3 .zip")
        model = getattr(stable_baselines3, context.settings.algorithm).load(path, device=context.device)
        space = model.observation_space
        if tuple(space.shape) != (context.obs_dim,) or tuple(model.action_space.shape) != (context.act_dim,):
            raise ConfigError(f"advisor sb3: {path} is a policy of observations {space.shape} and actions "
                              f"{model.action_space.shape}; task {context.card.id} has ({context.obs_dim},) and "
                              f"({context.act_dim},)")
        context.source = path
        return SB3Policy(model.policy, model.action_space)


class SB3Policy(torch.nn.Module):
    """obs (E, obs_dim) -> the SB3 policy's deterministic action (E, act_dim) in [-1, 1]."""

    def __init__(self, policy, action_space):
        super().__init__()
        self.policy = policy.eval()
        self.squashed = bool(getattr(policy, "squash_output", False))
        self.register_buffer("low", torch.as_tensor(action_space.low, dtype=torch.float32))
        self.register_buffer("high", torch.as_tensor(action_space.high, dtype=torch.float32))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        with torch.no_grad():
            action = self.policy._predict(obs, deterministic=True).float()
        if self.squashed:
            return action
        return (2 * (action - self.low) / (self.high - self.low) - 1).clamp(-1.0, 1.0)
