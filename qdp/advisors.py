"""Advisors: map a batch of observations (and the agent's actions) to advised actions, or to none.

An advisor is called every step for all seeds with ``(obs (E, obs_dim), agent_action (E, act_dim))``
and returns ``(advice (E, act_dim), given (E,) bool)``; the engine uses advice only where the gate
asked and `given` holds. Noise models wrap any advisor; each draws from per-seed streams.
"""

from __future__ import annotations

import torch

from qdp.networks import Actor
from qdp.rng import Stream


class PolicyAdvisor:
    """A pretrained policy (expert or sub-optimal expert), shared by all seeds."""

    def __init__(self, actor: Actor, device: torch.device):
        self.actor = actor.to(device)

    def __call__(self, obs: torch.Tensor, agent_action: torch.Tensor):
        advice = self.actor(obs.unsqueeze(0)).squeeze(0)  # seeds act as the batch of one policy
        return advice, torch.ones(obs.shape[0], dtype=torch.bool, device=obs.device)


class GaussianNoise:
    """Adds N(0, std^2) to the inner advisor's action, clipped to [-1, 1]."""

    def __init__(self, inner, std: float, stream: Stream):
        self.inner, self.std, self.stream = inner, std, stream

    def __call__(self, obs, agent_action):
        advice, given = self.inner(obs, agent_action)
        return (advice + self.std * self.stream.next()).clamp(-1.0, 1.0), given


class EpsilonRandom:
    """With probability epsilon the advice is a uniformly random action."""

    def __init__(self, inner, epsilon: float, coin: Stream, action: Stream):
        self.inner, self.epsilon, self.coin, self.action = inner, epsilon, coin, action

    def __call__(self, obs, agent_action):
        advice, given = self.inner(obs, agent_action)
        random_action = self.action.next() * 2.0 - 1.0
        flip = (self.coin.next() < self.epsilon).unsqueeze(1)
        return torch.where(flip, random_action, advice), given


class Abstain:
    """With probability q the advisor gives no advice when asked."""

    def __init__(self, inner, probability: float, coin: Stream):
        self.inner, self.probability, self.coin = inner, probability, coin

    def __call__(self, obs, agent_action):
        advice, given = self.inner(obs, agent_action)
        return advice, given & (self.coin.next() >= self.probability)


def build_advisor(actor: Actor, advice_cfg, seeds: tuple[int, ...], act_dim: int, chunk: int, device):
    """The configured advisor: the policy, then noise, epsilon-random and abstain models on top."""
    advisor = PolicyAdvisor(actor, device)
    if advice_cfg.advisor_noise > 0:
        advisor = GaussianNoise(advisor, advice_cfg.advisor_noise,
                                Stream(seeds, "advisor_noise", (act_dim,), "normal", chunk, device))
    if advice_cfg.advisor_epsilon > 0:
        advisor = EpsilonRandom(advisor, advice_cfg.advisor_epsilon,
                                Stream(seeds, "advisor_eps_coin", (), "uniform", chunk, device),
                                Stream(seeds, "advisor_eps_action", (act_dim,), "uniform", chunk, device))
    if advice_cfg.advisor_abstain > 0:
        advisor = Abstain(advisor, advice_cfg.advisor_abstain,
                          Stream(seeds, "advisor_abstain", (), "uniform", chunk, device))
    return advisor


def streams_of(advisor) -> dict[str, Stream]:
    """Every stream an advisor chain draws from, by attribute path (for checkpoints)."""
    out, depth = {}, 0
    while advisor is not None:
        for name in ("stream", "coin", "action"):
            stream = getattr(advisor, name, None)
            if isinstance(stream, Stream):
                out[f"{depth}.{name}"] = stream
        advisor, depth = getattr(advisor, "inner", None), depth + 1
    return out
