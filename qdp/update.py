"""The TD3 update step (SPEC §3) with the optional advantage loss (paper eq. 9), batched over seeds.

Losses are summed over seeds (each seed's loss is a mean over its batch), so seed k's gradients
come from seed k's data only and equal what a run of seed k alone computes.
"""

from __future__ import annotations

import copy
import sys
import typing

import torch

from qdp.config import RunConfig
from qdp.networks import Actor, TwinCritic
from qdp.rng import generator


def polyak(targets: list[torch.Tensor], online: list[torch.Tensor], tau: float) -> None:
    """target <- tau * online + (1 - tau) * target, in place, one fused op per list."""
    torch._foreach_lerp_(targets, online, tau)


def td_targets(actor: Actor, critic: TwinCritic, actor_target: list[torch.Tensor], critic_target: list[torch.Tensor],
               rew, next_obs, term, smoothing_noise, gamma: float, noise_clip: float) -> torch.Tensor:
    """y = r + gamma (1 - terminated) min_i Q'_i(s', pi'(s') + clip(eps)) ; all (E, B) but next_obs, noise (E, B, .).

    `actor_target`, `critic_target`: the target networks' parameters (`parameter_list()` order).
    """
    smoothing = smoothing_noise.clamp(-noise_clip, noise_clip)
    next_act = (actor.forward_with(actor_target, next_obs) + smoothing).clamp(-1.0, 1.0)
    q_next = critic.q(next_obs, next_act, critic_target).min(dim=1).values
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


class Nets(typing.NamedTuple):
    """The networks' code (`actor`, `critic`: forward functions) and the four parameter lists it runs on."""

    actor: Actor
    critic: TwinCritic
    actor_params: list[torch.Tensor]
    critic_params: list[torch.Tensor]
    actor_target_params: list[torch.Tensor]
    critic_target_params: list[torch.Tensor]


def critic_objective(critic_params: list[torch.Tensor], nets: Nets, batch, smoothing_noise, advised,
                     config: RunConfig) -> tuple[torch.Tensor, torch.Tensor]:
    """The critic's loss (TD loss summed over seeds, plus eq. 9 when `advised`) and the per-seed TD loss.

    Differentiable in `critic_params` only; the other networks' parameters come from `nets`. The eager
    path calls it with the critic's Parameters and `backward()`, the compiled path under `torch.func.grad`.
    """
    td3, advice = config.td3, config.advice
    obs, act, rew, next_obs, term = batch
    with torch.no_grad():
        y = td_targets(nets.actor, nets.critic, nets.actor_target_params, nets.critic_target_params, rew, next_obs,
                       term, smoothing_noise, td3.gamma, td3.target_noise_clip)
    per_seed = td_loss(nets.critic.q(obs, act, critic_params), y)
    loss = per_seed.sum()
    if advised is not None:
        obs_h, act_h, active = advised
        with torch.no_grad():
            policy_act = nets.actor.forward_with(nets.actor_params, obs_h)  # pi(s) detached: trains the critic only
        # one forward for Q(s, a_h) and Q(s, pi(s)): the batch holds both halves
        both_obs, both_act = torch.cat([obs_h, obs_h], dim=1), torch.cat([act_h, policy_act], dim=1)
        if advice.advantage_critics == "q1":
            q = nets.critic.q1(both_obs, both_act, critic_params).unsqueeze(1)
        else:
            q = nets.critic.q(both_obs, both_act, critic_params)
        q_h, q_pi = q.chunk(2, dim=2)
        loss = loss + advantage_loss(q_h, q_pi, active, advice.advantage_weight, advice.advantage_clamp)
    return loss, per_seed.detach()


def actor_objective(actor_params: list[torch.Tensor], nets: Nets, obs: torch.Tensor) -> torch.Tensor:
    """-Q1(s, pi(s)) averaged over the batch, summed over seeds; the critic's parameters are taken detached."""
    frozen = [p.detach() for p in nets.critic_params]  # no critic weight gradients
    return -nets.critic.q1(obs, nets.actor.forward_with(actor_params, obs), frozen).mean(dim=1).sum()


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
        self.compiled = None
        if td3.compile:
            from qdp.compiled_update import NO_COMPILER, CompiledUpdate, missing_compiler

            why = missing_compiler() if torch.device(device).type == "cpu" else None
            if why is None:
                self.compiled = CompiledUpdate(self)
            else:
                print(f"qdp: {NO_COMPILER.format(why=why)}", file=sys.stderr, flush=True)

    def nets(self, detach: bool = False) -> Nets:
        """The four networks' parameter lists (detached aliases for the compiled path)."""
        lists = [m.parameter_list() for m in (self.actor, self.critic, self.actor_target, self.critic_target)]
        if detach:
            lists = [[p.detach() for p in ps] for ps in lists]
        return Nets(self.actor, self.critic, *lists)

    def update(self, batch, smoothing_noise, advised=None) -> None:
        """One critic step and, every policy_delay steps, an actor step and target updates.

        batch: (obs, act, rew, next_obs, term) from B, each (E, B, ...); smoothing_noise (E, B, act_dim);
        advised: None or (obs_h, act_h, active) from B_h with active (E,) bool.
        """
        td3 = self.config.td3
        self.updates += 1
        with_actor = self.updates % td3.policy_delay == 0
        if self.compiled is not None:
            # read by the trainer's non-finite guard at episode ends
            self.td_loss = self.compiled(batch, smoothing_noise, advised, with_actor)
            return
        nets = self.nets()
        loss, self.td_loss = critic_objective(nets.critic_params, nets, batch, smoothing_noise, advised, self.config)
        self.critic_opt.zero_grad(set_to_none=True)
        loss.backward()
        self.critic_opt.step()
        if with_actor:
            self._actor_step(batch[0])
            polyak(nets.critic_target_params, nets.critic_params, td3.tau)
            polyak(nets.actor_target_params, nets.actor_params, td3.tau)

    def _actor_step(self, obs: torch.Tensor) -> None:
        nets = self.nets()
        loss = actor_objective(nets.actor_params, nets, obs)
        self.actor_opt.zero_grad(set_to_none=True)
        loss.backward()
        self.actor_opt.step()

    def state_dict(self) -> dict:
        return {name: getattr(self, name).state_dict() for name in self._PARTS} | {"updates": self.updates}

    def load_state_dict(self, state: dict) -> None:
        for name in self._PARTS:
            getattr(self, name).load_state_dict(state[name])
        self.updates = state["updates"]
        if self.compiled is not None:
            self.compiled.reset()  # the optimisers' state tensors were replaced
