"""Query rules (`advice.query_rule`): when each seed asks for advice this step. A rule is a `QueryRule` subclass,
registered by name (qdp.plugins `register_rule`; the built-in ones below the same way), built once per run with a
`RuleContext` and called each step with the step's `RuleInputs`. The pure tensor functions it may use are in
qdp.engine.advice.gates. A rule decides only *when* to ask; the advice cap, the advisor chain, the min-gap rule and
B_h apply to every rule in qdp.engine.advice.pipeline `Advice.act`.

What a rule declares (class attributes): `settings` (its own config keys, `plugin.<name>.*`; qdp.plugins `Setting`),
`state` (the attributes a checkpoint saves and restores: tensors, arrays, numbers), `logs` (names whose per-step
values, given to `self.log`, episodes.csv reports as the episode's mean, column `<name>_mean`). Hooks: `learn(b_h)`
beside each TD3 update, `after_step(inputs, executed, advised)` once the step's advice is decided.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass

import numpy as np
import torch

from qdp.engine.advice import gates
from qdp.engine.advice.ensemble import ActorEnsemble
from qdp.engine.rng import Stream

if typing.TYPE_CHECKING:
    from qdp.engine.buffers import AdviceBuffer


@dataclass
class RuleContext:
    """What a rule is built from: the run's `advice.*` config (`config`) and its own settings (`settings`, an
    attribute view of `plugin.<name>.*`), the seeds, the spaces, the device, I_R (`threshold`), the run's random
    streams (`stream` adds one, checkpointed with the rest), the TD3 config (`td3`) and `rng_chunk`."""

    config: object
    settings: object
    seeds: tuple[int, ...]
    obs_dim: int
    act_dim: int
    device: torch.device
    threshold: float
    streams: dict
    td3: object = None
    rng_chunk: int = 256

    @property
    def E(self) -> int:
        return len(self.seeds)

    def stream(self, name: str, shape: tuple[int, ...] = (), kind: str = "uniform", dtype=torch.float32) -> Stream:
        """A new per-seed random stream of the run (draws `next()` -> (E, *shape), `kind` uniform or normal); its
        numbers follow from the seeds and `name`, and a checkpoint keeps its position."""
        if name in self.streams:
            raise ValueError(f"the run has a random stream '{name}' already; give the rule's stream another name")
        self.streams[name] = Stream(self.seeds, name, shape, kind, self.rng_chunk, self.device, dtype)
        return self.streams[name]


@dataclass
class RuleInputs:
    """One step as a rule sees it, for E seeds: obs (E, obs_dim); `action`, the agent's proposal with its
    exploration noise (what runs unless advice replaces it); `actor_action`, the actor's own action before the
    noise; the twin `critic`; the env step (1-based); R_episode (E,, NaN before a seed's first episode) and I_R."""

    obs: torch.Tensor
    action: torch.Tensor
    actor_action: torch.Tensor
    critic: object
    step: int
    r_episode: torch.Tensor
    threshold: float

    def twin_q(self, action: torch.Tensor | None = None) -> torch.Tensor:
        """(E, 2): both critics' values of `action` (default: the proposal) at obs."""
        action = self.action if action is None else action
        return self.critic.q(self.obs.unsqueeze(1), action.unsqueeze(1)).squeeze(2)

    def gate_open(self) -> torch.Tensor:
        """(E,) bool: the return gate R_episode < I_R (paper eq. 8), open before a seed's first episode."""
        return gates.return_gate(self.r_episode, self.threshold)


class QueryRule:
    """The base of every query rule: subclass, declare `settings`/`state`/`logs`, implement `ask`."""

    settings: typing.ClassVar[dict] = {}
    """Own settings, name -> qdp.plugins.Setting (config keys `plugin.<rule>.<name>`)."""
    state: typing.ClassVar[tuple[str, ...]] = ()
    """Attributes saved in a checkpoint and restored on resume (override state_dict for anything else)."""
    logs: typing.ClassVar[tuple[str, ...]] = ()
    """Per-episode means for episodes.csv (`disagreement` is the standard column disagreement_mean; others add
    `<name>_mean`). Give each step's (E,) values to `self.log(name, values)`."""

    def __init__(self, context: RuleContext):
        self.context = context
        self.sums = {name: torch.zeros(context.E, device=context.device) for name in self.logs}

    def ask(self, inputs: RuleInputs) -> torch.Tensor:
        """(E,) bool: which seeds ask this step."""
        raise NotImplementedError

    def log(self, name: str, values: torch.Tensor) -> None:
        self.sums[name] += values

    def learn(self, b_h: AdviceBuffer | None) -> None:
        """Beside each TD3 update (once learning has started): the rule's own learning, if any."""

    def after_step(self, inputs: RuleInputs, executed: torch.Tensor, advised: torch.Tensor) -> None:
        """The step's outcome: executed actions (E, act_dim) and where advice counted (E,) bool."""

    def end_episodes(self, mask: torch.Tensor) -> None:
        """Seeds where `mask` (E,) holds ended an episode: their log sums go back to zero."""
        for total in self.sums.values():
            total.masked_fill_(mask, 0.0)

    def state_dict(self) -> dict:
        out = {name: _copy(getattr(self, name)) for name in self.state}
        out["log_sums"] = {n: s.clone() for n, s in self.sums.items()}
        return out

    def load_state_dict(self, state: dict) -> None:
        for name in self.state:
            if name in state:  # (a built-in rule reads checkpoints written before rules kept their own state)
                setattr(self, name, _copy(state[name]))
        for name, total in state.get("log_sums", {}).items():
            if name in self.sums:
                self.sums[name] = total.clone()


def _copy(value):
    return value.clone() if isinstance(value, torch.Tensor) else value.copy() if isinstance(value, np.ndarray) \
        else value


class QDPRule(QueryRule):
    """QDP (paper eq. 6-8): ask where the twin critics disagree more than anywhere in the window Que of the last
    `advice.queue_len` steps, under the return gate."""

    state = ("queue",)
    logs = ("disagreement",)

    def __init__(self, context: RuleContext):
        super().__init__(context)
        c = context.config
        self.queue = gates.empty_queue(context.E, c.queue_len, c.queue_prefill, context.device)

    def ask(self, inputs: RuleInputs) -> torch.Tensor:
        i_s = gates.disagreement(inputs.twin_q(), self.context.config.disagreement_abs)
        ask, self.queue = gates.qdp_query(i_s, self.queue, inputs.r_episode, inputs.threshold)
        self.log("disagreement", i_s)
        return ask


class BernoulliRule(QueryRule):
    """PHRL: ask with probability `advice.bernoulli_p` each step, under the same return gate."""

    def ask(self, inputs: RuleInputs) -> torch.Tensor:
        return gates.bernoulli_query(self.context.streams["ask"].next(), self.context.config.bernoulli_p,
                                     inputs.r_episode, inputs.threshold)


class AlwaysRule(QueryRule):
    """The upper bound of advice: ask every step the return gate is open."""

    def ask(self, inputs: RuleInputs) -> torch.Tensor:
        return inputs.gate_open()


class WindowRule(QueryRule):
    """A rule that asks where a score is in the top `advice.target_rate` of the last `advice.rule_window` steps'."""

    state = ("window",)
    logs = ("disagreement",)

    def __init__(self, context: RuleContext):
        super().__init__(context)
        self.window = gates.empty_window(context.E, context.config.rule_window, context.device)

    def above_window(self, score: torch.Tensor, rate: float) -> torch.Tensor:
        """Is `score` (E,) above the window's online top-`rate` threshold; the score then joins the window."""
        passed = score > gates.window_threshold(self.window, rate)
        self.window = gates.push(self.window, score)
        return passed


class NoveltyRule(WindowRule):
    """ThriftyDAgger's novelty: an ensemble's disagreement (the twin critics' |Q1 - Q2|, or with
    `advice.novelty_ensemble` K small actors' action variance, qdp.engine.advice.ensemble) in the top `target_rate`
    of the last `rule_window` steps, under the return gate. Its episodes log |Q1 - Q2| either way."""

    def __init__(self, context: RuleContext):
        super().__init__(context)
        c, self.ensemble = context.config, None
        if c.novelty_ensemble:
            stream = context.stream("novelty_ensemble", (c.novelty_ensemble, context.td3.batch_size), "uniform",
                                    torch.float64)
            self.ensemble = ActorEnsemble(context.seeds, c.novelty_ensemble, context.obs_dim, context.act_dim,
                                          c.ensemble_hidden, context.td3.actor_lr, stream, context.device,
                                          window=c.rule_window)

    def novelty(self, inputs: RuleInputs) -> torch.Tensor:
        """(E,): the novelty score of the step's state and proposal."""
        i_s = gates.disagreement(inputs.twin_q(), absolute=True)
        self.log("disagreement", i_s)
        if self.ensemble is None:
            return i_s
        if self.ensemble.due():  # the window's scores under the members as they are now
            self.window = self.ensemble.rescore(self.window)
        return self.ensemble.score(inputs.obs)

    def ask(self, inputs: RuleInputs) -> torch.Tensor:
        score = self.novelty(inputs)
        return self.above_window(score, self.context.config.target_rate) & inputs.gate_open()

    def learn(self, b_h) -> None:
        if self.ensemble is not None:
            self.ensemble.learn(b_h)

    def state_dict(self) -> dict:
        return {**super().state_dict(), "ensemble": None if self.ensemble is None else self.ensemble.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        if self.ensemble is not None:  # (a checkpoint of another ensemble setting is refused by its config check)
            self.ensemble.load_state_dict(state["ensemble"])


class RiskRule(WindowRule):
    """ThriftyDAgger's risk: the critics' pessimistic value min(Q1, Q2) of the proposal in the bottom `target_rate`
    of the last `rule_window` steps, under the return gate. Its episodes log the signed Q1 - Q2, like QDP's."""

    def ask(self, inputs: RuleInputs) -> torch.Tensor:
        q = inputs.twin_q()
        self.log("disagreement", gates.disagreement(q))
        risky = self.above_window(-q.min(dim=1).values, self.context.config.target_rate)
        return risky & inputs.gate_open()


class HysteresisRule(NoveltyRule):
    """LazyDAgger's switch on novelty: start asking above the top-`target_rate` threshold, stop below the
    top-`stop_rate` one (fewer context switches for a person)."""

    state = ("window", "asking")

    def __init__(self, context: RuleContext):
        super().__init__(context)
        self.asking = torch.zeros(context.E, dtype=torch.bool, device=context.device)

    def ask(self, inputs: RuleInputs) -> torch.Tensor:
        i_s = self.novelty(inputs)
        c = self.context.config
        start, stop = gates.window_thresholds(self.window, (c.target_rate, c.stop_rate))
        self.window = gates.push(self.window, i_s)
        self.asking = gates.hysteresis_query(i_s, self.asking, start, stop, inputs.r_episode, inputs.threshold)
        return self.asking
