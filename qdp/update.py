"""The TD3 update step (SPEC §3) with the optional advantage loss (paper eq. 9), batched over seeds.

Losses are summed over seeds (each seed's loss is a mean over its batch), so seed k's gradients
come from seed k's data only and equal what a run of seed k alone computes.
"""

from __future__ import annotations

import copy

import torch

from qdp.config import RunConfig
from qdp.networks import Actor, TwinCritic
from qdp.rng import generator


def polyak(targets: list[torch.Tensor], online: list[torch.Tensor], tau: float) -> None:
    """target <- tau * online + (1 - tau) * target, in place, one fused op per list."""
    torch._foreach_lerp_(targets, online, tau)


def td_targets(critic_target: TwinCritic, actor_target: Actor, rew, next_obs, term, smoothing_noise,
               gamma: float, noise_clip: float) -> torch.Tensor:
    """y = r + gamma (1 - terminated) min_i Q'_i(s', pi'(s') + clip(eps)) ; all (E, B) but next_obs, noise (E, B, .)."""
    next_act = (actor_target(next_obs) + smoothing_noise.clamp(-noise_clip, noise_clip)).clamp(-1.0, 1.0)
    q_next = critic_target.q(next_obs, next_act).min(dim=1).values
    return rew + gamma * (1.0 - term) * q_next


def td_loss(q: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
    """MSE(Q1, y) + MSE(Q2, y) per seed. q (E, 2, B), y (E, B) -> (E,)."""
    return ((q - y.unsqueeze(1)) ** 2).mean(dim=2).sum(dim=1)


def advantage_loss(q_advised: torch.Tensor, q_policy: torch.Tensor, active: torch.Tensor, weight: float,
                   clamp: float | None) -> torch.Tensor:
    """Paper eq. 9: -lambda * mean_b [Q(s, a_h) - Q(s, pi(s))], summed over seeds where `active`.

    q_advised, q_policy (E, C, B) for C critics (1 or 2); active (E,) bool (|B_h| >= batch).
    Gradient ascent on the advantage: the loss is minus it.
    """
    adv = q_advised - q_policy
    if clamp is not None:
        adv = adv.clamp(-clamp, clamp)
    per_seed = adv.mean(dim=2).sum(dim=1)
    return -(weight * per_seed * active.to(per_seed.dtype)).sum()


class TD3Learner:
    """Actor, twin critics, their targets and optimisers for E seeds."""

    _PARTS = ("actor", "critic", "actor_target", "critic_target", "actor_opt", "critic_opt")

    def __init__(self, config: RunConfig, obs_dim: int, act_dim: int, device: torch.device):
        td3 = config.td3
        self.config = config
        gens = [generator(s, "init") for s in config.seeds]
        low = {"float32": torch.float32, "bfloat16": torch.bfloat16}[td3.hidden_dtype]
        self.actor = Actor(obs_dim, act_dim, td3.hidden, gens, hidden_dtype=low).to(device)
        self.critic = TwinCritic(obs_dim, act_dim, td3.hidden, gens, hidden_dtype=low).to(device)
        self.actor_target = copy.deepcopy(self.actor).requires_grad_(False)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=td3.actor_lr, foreach=True)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=td3.critic_lr, foreach=True)
        self.updates = 0
        self.td_loss = torch.zeros(len(config.seeds), device=device)

    def update(self, batch, smoothing_noise, advised=None) -> None:
        """One critic step and, every policy_delay steps, an actor step and target updates.

        batch: (obs, act, rew, next_obs, term) from B, each (E, B, ...); smoothing_noise (E, B, act_dim);
        advised: None or (obs_h, act_h, active) from B_h with active (E,) bool.
        """
        td3, advice = self.config.td3, self.config.advice
        obs, act, rew, next_obs, term = batch
        with torch.no_grad():
            y = td_targets(self.critic_target, self.actor_target, rew, next_obs, term, smoothing_noise,
                           td3.gamma, td3.target_noise_clip)
        per_seed = td_loss(self.critic.q(obs, act), y)
        self.td_loss = per_seed.detach()  # read by the trainer's non-finite guard at episode ends
        loss = per_seed.sum()
        if advised is not None:
            obs_h, act_h, active = advised
            with torch.no_grad():
                policy_act = self.actor(obs_h)  # pi(s) detached: the loss trains the critic only
            # one forward for Q(s, a_h) and Q(s, pi(s)): the batch holds both halves
            both_obs, both_act = torch.cat([obs_h, obs_h], dim=1), torch.cat([act_h, policy_act], dim=1)
            if advice.advantage_critics == "q1":
                q = self.critic.q1(both_obs, both_act).unsqueeze(1)
            else:
                q = self.critic.q(both_obs, both_act)
            q_h, q_pi = q.chunk(2, dim=2)
            loss = loss + advantage_loss(q_h, q_pi, active, advice.advantage_weight, advice.advantage_clamp)
        self.critic_opt.zero_grad(set_to_none=True)
        loss.backward()
        self.critic_opt.step()
        self.updates += 1
        if self.updates % td3.policy_delay == 0:
            self._actor_step(obs)
            polyak(list(self.critic_target.parameters()), list(self.critic.parameters()), td3.tau)
            polyak(list(self.actor_target.parameters()), list(self.actor.parameters()), td3.tau)

    def _actor_step(self, obs: torch.Tensor) -> None:
        frozen = [p.detach() for p in self.critic.parameter_list()]  # no critic weight gradients
        loss = -self.critic.q1(obs, self.actor(obs), frozen).mean(dim=1).sum()
        self.actor_opt.zero_grad(set_to_none=True)
        loss.backward()
        self.actor_opt.step()

    def state_dict(self) -> dict:
        return {name: getattr(self, name).state_dict() for name in self._PARTS} | {"updates": self.updates}

    def load_state_dict(self, state: dict) -> None:
        for name in self._PARTS:
            getattr(self, name).load_state_dict(state[name])
        self.updates = state["updates"]
