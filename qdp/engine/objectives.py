"""One TD3 update with the advantage loss (paper eq. 9): `update` fixes its order (critic, then every
policy_delay updates the actor and both targets), the losses are pure functions of the networks' parameters.
The eager update (qdp.engine.update) and the compiled one (qdp.engine.compiled_update) both call `update`, each
with its own way to take a gradient step, so the two paths compute the same update.
"""

from __future__ import annotations

import typing

import torch

from qdp.config import RunConfig
from qdp.engine.networks import Actor, TwinCritic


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


def actor_objective(actor_params: list[torch.Tensor], nets: Nets,
                    obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """-Q1(s, pi(s)) averaged over the batch, summed over seeds, and the same value detached (the auxiliary output
    `torch.func.grad` needs); the critic's parameters are taken detached."""
    frozen = [p.detach() for p in nets.critic_params]  # no critic weight gradients
    loss = -nets.critic.q1(obs, nets.actor.forward_with(actor_params, obs), frozen).mean(dim=1).sum()
    return loss, loss.detach()


def update(nets: Nets, batch, smoothing_noise, advised, with_actor: bool, config: RunConfig, descend) -> torch.Tensor:
    """One TD3 update of E seeds; returns the per-seed TD loss (E,).

    1. critic: one gradient step on `critic_objective` (TD loss of both critics + eq. 9 on the B_h batch);
    2. with_actor (every `td3.policy_delay`-th update): one step on `actor_objective` (-Q1(s, pi(s))),
       then Polyak averaging of the critic's and the actor's targets (tau).
    descend(name, objective, *args) takes one optimiser step on the parameters of `name` ("critic" or "actor")
    down the gradient of the loss of objective(params, *args) -> (loss, aux) and returns aux (the critic's
    per-seed TD loss; the actor's loss): `loss.backward()` + torch.optim.Adam eagerly, `torch.func.grad` +
    the same Adam arithmetic when compiled.
    """
    td_per_seed = descend("critic", critic_objective, nets, batch, smoothing_noise, advised, config)
    if with_actor:
        descend("actor", actor_objective, nets, batch[0])
        with torch.no_grad():
            polyak(nets.critic_target_params, nets.critic_params, config.td3.tau)
            polyak(nets.actor_target_params, nets.actor_params, config.td3.tau)
    return td_per_seed
