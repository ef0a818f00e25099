"""AIM's query rule (Cai et al., "Robot-gated interactive imitation learning with adaptive intervention mechanism",
ICML 2025), adapted to qdp's advice loop.

AIM learns a proxy Q-function Q_I(s, a) that imitates when the advisor would step in: on the states where advice
was taken, the agent's proposal is pushed to +1 (the advisor disagreed with it) and the advisor's action to -1 (an
action the advisor accepts). The agent asks where Q_I(s, a_agent) is above its (1 - delta) quantile over the last
`window` steps, i.e. in the top `delta` share of recent scores; under qdp's return gate by default, so that it is
compared with QDP and PHRL at the same gate. One small MLP per seed, batched with bmm; its training pairs live in a
ring of the last `memory` advised steps; one Adam step per TD3 update.
"""

from __future__ import annotations

import math

import torch

from qdp import Setting
from qdp.engine.advice import gates
from qdp.engine.advice.rules import QueryRule, RuleContext, RuleInputs
from qdp.engine.rng import generator


class AIMRule(QueryRule):
    """AIM (ICML 2025): ask where a learned proxy Q_I(s, a) of the advisor's interventions is in its top `delta`
    share of the last `window` steps."""

    settings = {
        "delta": Setting(0.07, "share of recent steps whose proxy value passes the online threshold", minimum=1e-4,
                         maximum=1.0),
        "window": Setting(1000, "steps of recent proxy values that set the threshold", minimum=1),
        "memory": Setting(20_000, "advised steps kept (per seed) to train the proxy on", minimum=1),
        "hidden": Setting(64, "width of the proxy's two hidden layers", minimum=1),
        "lr": Setting(1e-3, "the proxy's Adam learning rate", minimum=0.0),
        "batch": Setting(64, "advised steps per proxy update (per seed)", minimum=1),
        "return_gate": Setting(True, "ask only while R_episode < I_R, as QDP and PHRL do"),
    }
    state = ("window", "obs", "agent", "advised", "filled", "pos")
    logs = ("disagreement", "proxy_q")

    def __init__(self, context: RuleContext):
        super().__init__(context)
        s, E, dev = context.settings, context.E, context.device
        obs_dim, act_dim = context.obs_dim, context.act_dim
        self.window = gates.empty_window(E, s.window, dev)
        self.obs = torch.zeros(E, s.memory, obs_dim, device=dev)
        self.agent = torch.zeros(E, s.memory, act_dim, device=dev)
        self.advised = torch.zeros(E, s.memory, act_dim, device=dev)
        self.filled = torch.zeros(E, dtype=torch.long, device=dev)
        self.pos = torch.zeros(E, dtype=torch.long, device=dev)
        generators = [generator(seed, "aim_proxy") for seed in context.seeds]  # a seed's net: its own numbers
        sizes = [obs_dim + act_dim, s.hidden, s.hidden, 1]
        self.params = []
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            bound = 1.0 / math.sqrt(fan_in)
            weight = torch.stack([(torch.rand(fan_in, fan_out, generator=g) * 2 - 1) * bound for g in generators])
            bias = torch.stack([(torch.rand(1, fan_out, generator=g) * 2 - 1) * bound for g in generators])
            self.params += [weight.to(dev).requires_grad_(), bias.to(dev).requires_grad_()]
        self.opt = torch.optim.Adam(self.params, lr=s.lr)
        self.draws = context.stream("aim_batch", (s.batch,), "uniform", torch.float64)

    def proxy(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """Q_I of (E, B, obs_dim) states and (E, B, act_dim) actions -> (E, B), in [-1, 1]."""
        x = torch.cat([obs, action], dim=2)
        for i in range(0, len(self.params), 2):
            x = torch.baddbmm(self.params[i + 1], x, self.params[i])
            x = torch.relu(x) if i + 2 < len(self.params) else torch.tanh(x)
        return x.squeeze(2)

    def ask(self, inputs: RuleInputs) -> torch.Tensor:
        self.log("disagreement", gates.disagreement(inputs.twin_q()))
        with torch.no_grad():
            score = self.proxy(inputs.obs.unsqueeze(1), inputs.action.unsqueeze(1)).squeeze(1)
        self.log("proxy_q", score)
        passed = score > gates.window_threshold(self.window, self.context.settings.delta)
        self.window = gates.push(self.window, score)
        return passed & inputs.gate_open() if self.context.settings.return_gate else passed

    def after_step(self, inputs: RuleInputs, executed: torch.Tensor, advised: torch.Tensor) -> None:
        """Keep the advised steps (where `advised`): the state, the agent's proposal and the advisor's action."""
        slot = self.pos.clone()
        rows = torch.arange(self.context.E, device=slot.device)
        keep = advised.unsqueeze(1)
        self.obs[rows, slot] = torch.where(keep, inputs.obs, self.obs[rows, slot])
        self.agent[rows, slot] = torch.where(keep, inputs.action, self.agent[rows, slot])
        self.advised[rows, slot] = torch.where(keep, executed, self.advised[rows, slot])
        step = advised.long()
        self.pos = (self.pos + step) % self.obs.shape[1]
        self.filled = torch.clamp(self.filled + step, max=self.obs.shape[1])

    def learn(self, b_h) -> None:
        """One Adam step on AIM's proxy loss: (Q_I(s, a_agent) - 1)^2 + (Q_I(s, a_advisor) + 1)^2 over a batch
        of each seed's kept advised steps (a seed with none takes no step)."""
        draws = self.draws.next()  # (E, batch)
        size = self.filled.clamp(min=1).unsqueeze(1)
        index = (draws * size).long().clamp_(max=self.obs.shape[1] - 1)
        back = (self.pos.unsqueeze(1) - 1 - index) % self.obs.shape[1]  # the newest `filled` slots
        pick = back.unsqueeze(2)
        obs = self.obs.gather(1, pick.expand(-1, -1, self.obs.shape[2]))
        agent = self.agent.gather(1, pick.expand(-1, -1, self.agent.shape[2]))
        advised = self.advised.gather(1, pick.expand(-1, -1, self.advised.shape[2]))
        loss_each = (self.proxy(obs, agent) - 1).square().mean(1) + (self.proxy(obs, advised) + 1).square().mean(1)
        loss = (loss_each * (self.filled > 0).to(loss_each.dtype)).sum()
        self.opt.zero_grad(set_to_none=True)
        loss.backward()
        self.opt.step()

    def state_dict(self) -> dict:
        return {**super().state_dict(), "params": [p.detach().clone() for p in self.params],
                "opt": self.opt.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        with torch.no_grad():
            for p, saved in zip(self.params, state["params"]):
                p.copy_(saved)
        self.opt.load_state_dict(state["opt"])
