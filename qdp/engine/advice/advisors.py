"""Advisors: map a batch of observations (and the agent's actions) to advised actions, or to none.

The protocol (`Advisor`): called every step for all seeds with ``(obs (E, obs_dim), agent (E, act_dim),
ask (E,) bool, step)`` it returns ``(advice (E, act_dim), given (E,) bool)``; the engine uses advice only
where the rule asked and `given` holds. A simulated advisor answers everywhere (it never reads `ask`,
so the loop needs no host sync); an interactive one (qdp.engine.advice.person) answers where asked. Hooks:
`start()`, `end_episodes(done)`, `state_dict`/`load_state_dict` (what a checkpoint must keep beyond the random
streams), `interrupt()` (a stop was requested: stop waiting) and `close()`.

Backends (`advice.advisor`): `expert`/`subexpert` (a pretrained policy), `human` (a person at a window),
`replay` (a recorded person's answers), `clone` (a policy fitted to them). Noise models wrap any backend
(`delay` innermost, then Gaussian noise, epsilon-random, abstain); each draws from per-seed streams.
"""

from __future__ import annotations

import torch

from qdp.engine.networks import Actor
from qdp.engine.rng import Stream


class Advisor:
    """The protocol, with do-nothing hooks (see the module docstring)."""

    takes_over = False
    """True: the advisor may give advice where it was not asked; it is then called with `may` (E,) bool, where the
    return gate and the advice cap let it (a person taking over; qdp.engine.advice.person)."""

    def __call__(self, obs: torch.Tensor, agent: torch.Tensor, ask: torch.Tensor, step: int, may=None):
        raise NotImplementedError

    def start(self) -> None:
        """A run starts fresh (no checkpoint to resume): drop what a killed attempt may have left (logs)."""

    def end_episodes(self, done: list[int], returns=None) -> None:
        """The episodes of seed indices `done` ended (after the step that ended them); `returns` (E,): the episodes'
        returns so far (those of `done` are final)."""

    def state_dict(self) -> dict:
        return {}

    def load_state_dict(self, state: dict) -> None:
        pass

    def interrupt(self) -> None:
        """SIGINT/SIGTERM arrived: an advisor that waits for a person stops waiting."""

    def stop_reason(self) -> str | None:
        """Why the run stops, where the advisor knows it ("closed": a person closed the window), else None."""
        return None

    def end_session(self, reason: str) -> None:
        """The run stops here, checkpointed (`reason`: "closed" or "stopped"): an advisor that keeps a log writes
        the session's last row."""

    def close(self) -> None:
        pass


class Wrapper(Advisor):
    """A noise model around another advisor; the hooks reach the inner one."""

    def __init__(self, inner: Advisor):
        self.inner = inner

    takes_over = property(lambda self: self.inner.takes_over)

    def answer(self, obs, agent, ask, step, may=None):
        """The inner advisor's answer; `may` only to one that takes over (an advisor written before take-over, with
        the four-argument call, still works inside a noise model)."""
        return self.inner(obs, agent, ask, step) if may is None else self.inner(obs, agent, ask, step, may)

    def start(self) -> None:
        self.inner.start()

    def end_episodes(self, done: list[int], returns=None) -> None:
        self.inner.end_episodes(done) if returns is None else self.inner.end_episodes(done, returns)

    def state_dict(self) -> dict:
        return {"inner": self.inner.state_dict(), **self.own_state()}

    def load_state_dict(self, state: dict) -> None:
        self.inner.load_state_dict(state.get("inner", {}))
        self.load_own_state(state)

    def own_state(self) -> dict:
        return {}

    def load_own_state(self, state: dict) -> None:
        pass

    def interrupt(self) -> None:
        self.inner.interrupt()

    def stop_reason(self) -> str | None:
        return self.inner.stop_reason()

    def end_session(self, reason: str) -> None:
        self.inner.end_session(reason)

    def close(self) -> None:
        self.inner.close()


class PolicyAdvisor(Advisor):
    """A pretrained (or cloned) policy, shared by all seeds."""

    def __init__(self, actor: Actor, device: torch.device):
        self.actor = actor.to(device)

    def __call__(self, obs, agent, ask, step, may=None):
        advice = self.actor(obs.unsqueeze(0)).squeeze(0)  # seeds act as the batch of one policy
        return advice, torch.ones(obs.shape[0], dtype=torch.bool, device=obs.device)


class Delay(Wrapper):
    """A person who reacts late: the inner advisor answers for the state `k` steps earlier in the episode.
    For the first k steps of an episode there is no such state and it abstains. No host sync: the history is a
    device ring of k + 1 observations per seed, written in lockstep; `age` counts each seed's episode steps."""

    def __init__(self, inner: Advisor, k: int, seeds: int, obs_dim: int, device: torch.device):
        super().__init__(inner)
        self.k, self.pos = k, 0
        self.history = torch.zeros(seeds, k + 1, obs_dim, device=device)
        self.age = torch.zeros(seeds, dtype=torch.long, device=device)

    def __call__(self, obs, agent, ask, step, may=None):
        self.history[:, self.pos] = obs
        self.pos = (self.pos + 1) % (self.k + 1)
        self.age += 1
        advice, given = self.answer(self.history[:, self.pos], agent, ask, step, may)  # slot written k calls ago
        return advice, given & (self.age > self.k)

    def end_episodes(self, done: list[int], returns=None) -> None:
        self.age[done] = 0
        super().end_episodes(done, returns)

    def own_state(self) -> dict:
        return {"history": self.history.clone(), "age": self.age.clone(), "pos": self.pos}

    def load_own_state(self, state: dict) -> None:
        self.history, self.age, self.pos = state["history"].clone(), state["age"].clone(), state["pos"]


class GaussianNoise(Wrapper):
    """Adds N(0, std^2) to the inner advisor's action, clipped to [-1, 1]."""

    def __init__(self, inner: Advisor, std: float, stream: Stream):
        super().__init__(inner)
        self.std, self.stream = std, stream

    def __call__(self, obs, agent, ask, step, may=None):
        advice, given = self.answer(obs, agent, ask, step, may)
        return (advice + self.std * self.stream.next()).clamp(-1.0, 1.0), given


class EpsilonRandom(Wrapper):
    """With probability epsilon the advice is a uniformly random action."""

    def __init__(self, inner: Advisor, epsilon: float, coin: Stream, action: Stream):
        super().__init__(inner)
        self.epsilon, self.coin, self.action = epsilon, coin, action

    def __call__(self, obs, agent, ask, step, may=None):
        advice, given = self.answer(obs, agent, ask, step, may)
        random_action = self.action.next() * 2.0 - 1.0
        flip = (self.coin.next() < self.epsilon).unsqueeze(1)
        return torch.where(flip, random_action, advice), given


class Abstain(Wrapper):
    """With probability q the advisor gives no advice when asked."""

    def __init__(self, inner: Advisor, probability: float, coin: Stream):
        super().__init__(inner)
        self.probability, self.coin = probability, coin

    def __call__(self, obs, agent, ask, step, may=None):
        advice, given = self.answer(obs, agent, ask, step, may)
        return advice, given & (self.coin.next() >= self.probability)


def build_advisor(base: Advisor | Actor, advice_cfg, seeds: tuple[int, ...], act_dim: int, chunk: int, device,
                  obs_dim: int | None = None):
    """The configured advisor chain on `base` (a backend, or an Actor for a policy backend): delay innermost,
    then noise, epsilon-random and abstain; and the random streams it draws from, by name:
    (advisor, {name: Stream}). The caller owns the streams (checkpoints)."""
    advisor = PolicyAdvisor(base, device) if isinstance(base, Actor) else base
    streams = {}
    if advice_cfg.advisor_delay > 0:
        advisor = Delay(advisor, advice_cfg.advisor_delay, len(seeds), obs_dim, device)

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


def describe_advisor(advice_cfg, source: str = "") -> str:
    """The advisor chain in words, for the run's first lines: who answers (from `source`, e.g. the policy file) and
    what is done to the answers."""
    delay = advice_cfg.advisor_delay
    models = [f"answers {delay} steps late (abstains in an episode's first {delay})" if delay else "",
              f"Gaussian noise sigma {advice_cfg.advisor_noise:g}" if advice_cfg.advisor_noise else "",
              f"a uniformly random action with probability {advice_cfg.advisor_epsilon:g}"
              if advice_cfg.advisor_epsilon else "",
              f"abstains with probability {advice_cfg.advisor_abstain:g}" if advice_cfg.advisor_abstain else ""]
    models = [m for m in models if m]
    who = f"{advice_cfg.advisor} ({source})" if source else advice_cfg.advisor
    return who + (f"; {', '.join(models)}" if models else "; its answers as given")


def legacy_stream_names(advice_cfg) -> dict[str, str]:
    """Checkpoints before 2026-12-14 named the advisor's streams by their place in the chain ('advisor.0.coin',
    outermost first); old name -> today's name, for the checkpoint converter."""
    chain = [(advice_cfg.advisor_abstain > 0, {"coin": "advisor_abstain"}),
             (advice_cfg.advisor_epsilon > 0, {"coin": "advisor_eps_coin", "action": "advisor_eps_action"}),
             (advice_cfg.advisor_noise > 0, {"stream": "advisor_noise"})]
    names = {}
    for depth, (_, fields) in enumerate(c for c in chain if c[0]):
        for field, name in fields.items():
            names[f"advisor.{depth}.{field}"] = name
    return names
