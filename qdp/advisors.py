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
    """The configured advisor (the policy, then noise, epsilon-random and abstain models on top) and the random
    streams it draws from, by name: (advisor, {name: Stream}). The caller owns the streams (checkpoints)."""
    advisor, streams = PolicyAdvisor(actor, device), {}

    def stream(name: str, shape: tuple[int, ...], kind: str) -> Stream:
        streams[name] = Stream(seeds, name, shape, kind, chunk, device)
        return streams[name]

    if advice_cfg.advisor_noise > 0:
        advisor = GaussianNoise(advisor, advice_cfg.advisor_noise, stream("advisor_noise", (act_dim,), "normal"))
    if advice_cfg.advisor_epsilon > 0:
        advisor = EpsilonRandom(advisor, advice_cfg.advisor_epsilon, stream("advisor_eps_coin", (), "uniform"),
                                stream("advisor_eps_action", (act_dim,), "uniform"))
    if advice_cfg.advisor_abstain > 0:
        advisor = Abstain(advisor, advice_cfg.advisor_abstain, stream("advisor_abstain", (), "uniform"))
    return advisor, streams


def legacy_stream_names(advice_cfg) -> dict[str, str]:
    """Checkpoints before 2026-12-14 named the advisor's streams by their place in the chain ('advisor.0.coin',
    outermost first); old name -> today's name, for the checkpoint converter."""
    chain = [("advisor_abstain" if advice_cfg.advisor_abstain > 0 else None, {"coin": "advisor_abstain"}),
             ("eps" if advice_cfg.advisor_epsilon > 0 else None,
              {"coin": "advisor_eps_coin", "action": "advisor_eps_action"}),
             ("noise" if advice_cfg.advisor_noise > 0 else None, {"stream": "advisor_noise"})]
    names = {}
    for depth, (_, fields) in enumerate(c for c in chain if c[0] is not None):
        for field, name in fields.items():
            names[f"advisor.{depth}.{field}"] = name
    return names
