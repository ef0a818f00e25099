"""The query rules (`advice.gate`): when each seed asks for advice this step, from pure tensor functions in
qdp.engine.advice.gates. A rule decides only *when* to ask; the advice cap, the advisor chain, the min-gap rule and
B_h apply to every rule in qdp.engine.advice.pipeline `Advice.act`.
"""

from __future__ import annotations

import typing

import torch

from qdp.engine.advice import gates

if typing.TYPE_CHECKING:
    from qdp.engine.advice.pipeline import Advice


def _ask_qdp(advice: Advice, obs: torch.Tensor, agent: torch.Tensor, critic) -> torch.Tensor:
    """QDP (paper eq. 6-8): ask where the twin critics disagree more than anywhere in the window."""
    i_s = gates.disagreement(_twin_q(critic, obs, agent), advice.config.disagreement_abs)
    ask, advice.queue = gates.qdp_query(i_s, advice.queue, advice.r_episode_t, advice.threshold)
    advice.counters["dis_sum"] += i_s
    return ask


def _ask_bernoulli(advice: Advice, obs: torch.Tensor, agent: torch.Tensor, critic) -> torch.Tensor:
    """PHRL: ask with probability p each step, under the same return gate."""
    return gates.bernoulli_query(advice.ask_stream.next(), advice.config.bernoulli_p, advice.r_episode_t,
                                 advice.threshold)


def _ask_always(advice: Advice, obs: torch.Tensor, agent: torch.Tensor, critic) -> torch.Tensor:
    """The upper bound of advice: ask every step the return gate is open."""
    return gates.return_gate(advice.r_episode_t, advice.threshold)


def _twin_q(critic, obs: torch.Tensor, agent: torch.Tensor) -> torch.Tensor:
    """(E, 2): both critics' values of the agent's action."""
    return critic.q(obs.unsqueeze(1), agent.unsqueeze(1)).squeeze(2)


def _above_window(advice: Advice, score: torch.Tensor, rate: float) -> torch.Tensor:
    """Is `score` (E,) above the window's online top-`rate` threshold; the score then joins the window."""
    passed = score > gates.window_threshold(advice.window, rate)
    advice.window = gates.push(advice.window, score)
    return passed


def _novelty(advice: Advice, obs: torch.Tensor, agent: torch.Tensor, critic) -> torch.Tensor:
    """(E,): the novelty score, the twin critics' |Q1 - Q2| or, with `advice.novelty_ensemble`, the actor
    ensemble's action variance (qdp.engine.advice.ensemble); the episode log's disagreement is |Q1 - Q2| either way."""
    i_s = gates.disagreement(_twin_q(critic, obs, agent), absolute=True)
    advice.counters["dis_sum"] += i_s
    if advice.ensemble is None:
        return i_s
    if advice.ensemble.due():  # the window's scores under the members as they are now
        advice.window = advice.ensemble.rescore(advice.window)
    return advice.ensemble.score(obs)


def _ask_novelty(advice: Advice, obs: torch.Tensor, agent: torch.Tensor, critic) -> torch.Tensor:
    """ThriftyDAgger's novelty: an ensemble's disagreement (the twin critics, or K small actors) in the top
    `target_rate` of the last `rule_window` steps, under the return gate."""
    score = _novelty(advice, obs, agent, critic)
    return _above_window(advice, score, advice.config.target_rate) & gates.return_gate(advice.r_episode_t,
                                                                                        advice.threshold)


def _ask_risk(advice: Advice, obs: torch.Tensor, agent: torch.Tensor, critic) -> torch.Tensor:
    """ThriftyDAgger's risk: the critics' (pessimistic) value of the agent's action in the bottom `target_rate` of
    the last `rule_window` steps, under the return gate."""
    q = _twin_q(critic, obs, agent)
    advice.counters["dis_sum"] += gates.disagreement(q)
    risky = _above_window(advice, -q.min(dim=1).values, advice.config.target_rate)
    return risky & gates.return_gate(advice.r_episode_t, advice.threshold)


def _ask_hysteresis(advice: Advice, obs: torch.Tensor, agent: torch.Tensor, critic) -> torch.Tensor:
    """LazyDAgger's switch on novelty: start asking above the top-`target_rate` threshold, stop below the
    top-`stop_rate` one (fewer context switches for a person)."""
    i_s = _novelty(advice, obs, agent, critic)
    config = advice.config
    start, stop = gates.window_thresholds(advice.window, (config.target_rate, config.stop_rate))
    advice.window = gates.push(advice.window, i_s)
    advice.asking = gates.hysteresis_query(i_s, advice.asking, start, stop, advice.r_episode_t, advice.threshold)
    return advice.asking


QUERY_RULES = {"qdp": _ask_qdp, "bernoulli": _ask_bernoulli, "always": _ask_always, "novelty": _ask_novelty,
               "risk": _ask_risk, "hysteresis": _ask_hysteresis}
"""advice.gate -> rule(advice, obs (E, obs_dim), agent action (E, act_dim), critic) -> ask (E,) bool.
`never` (TD3) has no rule: such a run has no Advice object's advisor and never asks."""
