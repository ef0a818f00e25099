"""The advice path of a run: when to ask (the run's query rule, qdp.engine.advice.rules), who answers, which
answers count, what goes into B_h, and the per-episode and per-run advice counts. One object per run, batched
over the E seeds; it saves and loads its own state (the rule's and the advisor's with it).

Per step: ``act(obs, agent, critic, step, actor_action)`` -> the executed actions (E, act_dim). Per finished
episode: ``end_episodes(done, counts, returns)`` folds the episode's counters into the run totals and R_episode.
"""

from __future__ import annotations

import numpy as np
import torch

from qdp import plugins
from qdp.engine.advice import gates
from qdp.engine.advice.backends import load_advisor
from qdp.engine.advice.rules import QueryRule, RuleContext, RuleInputs
from qdp.engine.buffers import AdviceBuffer

COUNTERS = ("asked", "advised", "rejected", "abstained", "switches")
"""Per-episode device counters (E,), zeroed when a seed's episode ends (the rule's own log sums beside them)."""


def build_rule(advice, seeds: tuple[int, ...], obs_dim: int, act_dim: int, threshold: float, streams: dict,
               device, td3=None, rng_chunk: int = 256, plugin: dict | None = None) -> QueryRule | None:
    """The query rule of AdviceConfig `advice` (None for `never`): its registered class built with the run's context
    (`td3`: the TD3Config, default the defaults) and, for a plugin rule, its settings (`plugin`: a RunConfig's
    `plugin` field, part -> {setting: value}; missing ones take their defaults)."""
    if advice.query_rule == "never":
        return None
    from qdp.config import TD3Config

    part = plugins.get("rule", advice.query_rule)
    values = plugins.plugin_settings(part, dict((plugin or {}).get(advice.query_rule, {})))
    context = RuleContext(advice, plugins.settings_view(values), tuple(seeds), obs_dim, act_dim, device, threshold,
                          streams, td3 or TD3Config(), rng_chunk)
    return part.load()(context)


def rule_logs(run_config) -> tuple[str, ...]:
    """The per-episode logs of the run's query rule (empty for `never`)."""
    rule = run_config.advice.query_rule
    return () if rule == "never" else tuple(plugins.get("rule", rule).load().logs)


class Advice:
    """Query rule, R_episode, advisor, min-gap rule, advice cap, B_h writes and the advice counts.

    config: an AdviceConfig; threshold: I_R; seeds: E; rule: the run's QueryRule and advisor its advisor chain
    (None both for TD3); b_h: B_h (None without the advantage loss).
    """

    def __init__(self, config, threshold: float, seeds: int, rule: QueryRule | None, advisor,
                 b_h: AdviceBuffer | None, device: torch.device):
        self.config, self.threshold, self.E, self.device = config, threshold, seeds, device
        self.rule, self.advisor, self.b_h = rule, advisor, b_h
        self.expert_path = None
        """The policy file the advisor came from (set by `for_run`)."""
        self.prompted = torch.zeros(seeds, dtype=torch.bool, device=device)  # last step prompted (context switches)
        self.r_episode = np.full(seeds, np.nan)        # host, float64: the gate's R_episode
        self.advice_total = np.zeros(seeds, dtype=np.int64)
        self.queries_total = np.zeros(seeds, dtype=np.int64)
        self.counters = {n: torch.zeros(seeds, device=device) for n in COUNTERS}
        self.sync()

    @classmethod
    def for_run(cls, config, card, obs_dim: int, act_dim: int, capacity: int, streams, expert, device,
                folder=None, frame=None, render_fps: float = 30.0) -> Advice:
        """The advice path of a run of RunConfig `config` on `card`: its advisor (read from `expert`, else the
        shipped file; none for TD3), whose random streams join `streams`, its query rule (`build_rule`), B_h of
        `capacity` slots per seed when the advantage loss is on, and I_R (the config's, else the card's).
        `expert_path` says which file the advisor came from (None without one). folder, frame, render_fps: where a
        human advisor writes its log, how it gets the env's picture and at what rate (backends.load_advisor)."""
        advice, seeds = config.advice, config.seeds
        advisor, path = None, None
        if advice.query_rule != "never":
            advisor, advisor_streams, path = load_advisor(config, card, expert, obs_dim, act_dim, device, folder,
                                                          frame, render_fps)
            streams.update(advisor_streams)
        E = len(seeds)
        b_h = AdviceBuffer(E, capacity, obs_dim, act_dim, device) if advice.advantage_loss else None
        threshold = card.return_gate if advice.return_gate is None else advice.return_gate
        rule = build_rule(advice, seeds, obs_dim, act_dim, threshold, streams, device, config.td3, config.rng_chunk,
                          config.plugin)
        out = cls(advice, threshold, E, rule, advisor, b_h, device)
        out.expert_path = path
        return out

    def sync(self) -> None:
        """The device copies of R_episode and of the advice total (they change only when an episode ends)."""
        self.r_episode_t = torch.as_tensor(self.r_episode, dtype=torch.float32, device=self.device)
        self.advice_total_t = torch.as_tensor(self.advice_total, dtype=torch.float32, device=self.device)

    @torch.no_grad()
    def act(self, obs: torch.Tensor, agent: torch.Tensor, critic, step: int = 0,
            actor_action: torch.Tensor | None = None) -> torch.Tensor:
        """The executed actions at env step `step` (1-based) for the proposal `agent` (the actor's action
        `actor_action` with its exploration noise): the advisor's where the rule asked and the answer was
        given and counts, else the agent's. An interactive advisor is prompted only where the rule asked and the
        advice cap (if any) is not reached; one that `takes_over` (a person in take-over pace, its replay) may also
        give advice unasked wherever the return gate is open and the cap not reached (`may`)."""
        if self.advisor is None:
            return agent
        config, counters = self.config, self.counters
        inputs = self.inputs(obs, agent, critic, step, actor_action)
        ask = prompt = self.rule.ask(inputs)
        if config.advice_cap is not None:  # advice so far (ended episodes + this one) below the cap
            under_cap = self.advice_total_t + counters["advised"] < config.advice_cap
            prompt = ask & under_cap
        if self.advisor.takes_over:  # a person may also act unasked, where the return gate is open, under the cap
            may = gates.return_gate(self.r_episode_t, self.threshold)
            may = may & under_cap if config.advice_cap is not None else may
            advised_action, given = self.advisor(obs, agent, prompt, step, may)
            offered = prompt | may
        else:
            advised_action, given = self.advisor(obs, agent, prompt, step)
            offered = prompt
        far_enough = (advised_action - agent).abs().mean(dim=1) > config.advice_min_gap
        use = offered & given & far_enough
        counters["asked"] += ask
        counters["abstained"] += ask & ~given
        counters["rejected"] += ask & given & ~far_enough
        counters["advised"] += use
        counters["switches"] += prompt & ~self.prompted  # a person called in from something else
        self.prompted = prompt
        if self.b_h is not None:
            self.b_h.add(obs, advised_action, use)
        executed = torch.where(use.unsqueeze(1), advised_action, agent)
        self.rule.after_step(inputs, executed, use)
        return executed

    def inputs(self, obs: torch.Tensor, agent: torch.Tensor, critic, step: int = 0,
               actor_action: torch.Tensor | None = None) -> RuleInputs:
        """The step as the rule sees it (`actor_action` None: the proposal itself)."""
        return RuleInputs(obs, agent, agent if actor_action is None else actor_action, critic, step, self.r_episode_t,
                          self.threshold)

    def learn(self) -> None:
        """The advice path's own learning, beside each TD3 update: the rule's (e.g. the novelty ensemble's step on
        B_h)."""
        if self.rule is not None:
            self.rule.learn(self.b_h)

    def episode_counts(self) -> dict[str, np.ndarray]:
        """This episode's counters and the rule's log sums (as `log:<name>`) on the host (one sync, at an
        episode's end); copies: on a CPU device `.numpy()` would share memory with the counters that
        `end_episodes` zeroes."""
        sums = {} if self.rule is None else {f"log:{n}": s for n, s in self.rule.sums.items()}
        return {n: c.cpu().numpy().copy() for n, c in (self.counters | sums).items()}

    def log_names(self) -> tuple[str, ...]:
        """The rule's per-episode logs (empty for TD3)."""
        return () if self.rule is None else tuple(self.rule.logs)

    def end_episodes(self, done: list[int], counts: dict[str, np.ndarray], returns: np.ndarray) -> None:
        """Fold the finished seeds' episode into the totals and R_episode, then zero their counters."""
        for k in done:
            self.advice_total[k] += int(counts["advised"][k])
            self.queries_total[k] += int(counts["asked"][k])
            self.r_episode[k] = gates.update_return_average(self.r_episode[k], returns[k], self.config.return_average,
                                                            self.config.return_ema)
        if self.advisor is not None:
            self.advisor.end_episodes(done, returns)
        mask = np.zeros(self.E, dtype=bool)
        mask[done] = True
        m = torch.as_tensor(mask, device=self.device)
        for counter in self.counters.values():
            counter.masked_fill_(m, 0.0)
        if self.rule is not None:
            self.rule.end_episodes(m)
        self.prompted = self.prompted & ~m  # a new episode's first prompt is a switch
        self.sync()

    def start(self) -> None:
        if self.advisor is not None:
            self.advisor.start()

    def interrupt(self) -> None:
        if self.advisor is not None:
            self.advisor.interrupt()

    def end_session(self) -> str:
        """The run stops here: why ("closed": a person closed the window; else "stopped"), after the advisor wrote
        the session's last row (a person's advice log)."""
        reason = (self.advisor.stop_reason() if self.advisor is not None else None) or "stopped"
        if self.advisor is not None:
            self.advisor.end_session(reason)
        return reason

    def close(self) -> None:
        if self.advisor is not None:
            self.advisor.close()

    def mean_r_episode(self) -> float:
        """Mean R_episode over the seeds that have ended an episode (NaN before any has)."""
        known = self.r_episode[~np.isnan(self.r_episode)]
        return float(known.mean()) if known.size else float("nan")

    def state_dict(self) -> dict:
        return {"rule": None if self.rule is None else self.rule.state_dict(),
                "prompted": self.prompted.clone(),
                "r_episode": self.r_episode.copy(),
                "advice_total": self.advice_total.copy(), "queries_total": self.queries_total.copy(),
                "counters": {n: c.clone() for n, c in self.counters.items()},
                "human": None if self.b_h is None else self.b_h.state_dict(),  # B_h (the checkpoint's key)
                "advisor": {} if self.advisor is None else self.advisor.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        self.r_episode, self.advice_total = state["r_episode"].copy(), state["advice_total"].copy()
        self.queries_total = state["queries_total"].copy()
        zeros = torch.zeros(self.E, device=self.device)  # a counter added since the checkpoint starts at 0
        self.counters = {n: state["counters"].get(n, zeros).clone() for n in COUNTERS}
        self.prompted = state.get("prompted", self.prompted).clone()
        if self.rule is not None:
            if "rule" in state:
                self.rule.load_state_dict(state["rule"])
            else:  # checkpoints before rules kept their own state (2026-12-24): queue, window, asking, ensemble at
                legacy = dict(state)  # the top, and the disagreement's episode sum among the counters
                if "dis_sum" in state["counters"] and "disagreement" in self.rule.sums:
                    legacy["log_sums"] = {"disagreement": state["counters"]["dis_sum"]}
                self.rule.load_state_dict(legacy)
        if self.b_h is not None:
            self.b_h.load_state_dict(state["human"])
        if self.advisor is not None:  # checkpoints before the advisor protocol (2026-12-16) hold no advisor state
            self.advisor.load_state_dict(state.get("advisor", {}))
        self.sync()
