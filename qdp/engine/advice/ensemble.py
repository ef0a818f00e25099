"""ThriftyDAgger's novelty ensemble for the `novelty` and `hysteresis` rules (`advice.novelty_ensemble` = K >= 2):
K small deterministic policies per seed, fitted by behaviour cloning to the advised pairs in B_h, each on its own
minibatch draws; a state's novelty is how much their actions disagree there (the variance across members, averaged
over action dimensions). Where the expert has shown what to do, the members agree; elsewhere each extrapolates from
its own initialisation and data. The members never act: the TD3 actor does.

The members learn every update, so a state's score falls as they fit B_h: a threshold set from the window of older
scores would then pass fewer than `target_rate` of new ones (measured: ~2% for a 7% target). ThriftyDAgger sets its
threshold under the current model; here the ensemble keeps the window's states and rescores them all every
`RESCORE_EVERY` steps, so the window holds scores of at most that many steps' staleness.

All E x K members are one GroupMLP (seed-major groups: seed k's members are groups kK .. kK + K - 1), each
initialised from its own (seed, member) generator and updated from its own seed's B_h only, so seed k's members do
not depend on which other seeds share the process. One batched forward per step, one batched update per TD3 update;
no host sync.
"""

from __future__ import annotations

import torch

from qdp.engine.buffers import AdviceBuffer
from qdp.engine.networks import GroupMLP
from qdp.engine.rng import Stream, generator

RESCORE_EVERY = 100
"""Steps between two rescorings of the rule's window under the current members (W x K forwards per seed each)."""


class ActorEnsemble:
    """K members per seed for E seeds: `disagreement(obs)` scores states, `learn(b_h)` fits B_h one step.

    stream: uniform draws (E, K, batch) picking each member's minibatch from its seed's B_h (`batch_stream`).
    """

    def __init__(self, seeds: tuple[int, ...], members: int, obs_dim: int, act_dim: int, hidden: int, lr: float,
                 stream: Stream, device: torch.device, window: int = 1000):
        self.E, self.K, self.obs_dim, self.act_dim = len(seeds), members, obs_dim, act_dim
        self.states = torch.zeros(self.E, window, obs_dim, device=device)  # ring: the window's states
        self.seen = 0  # states scored so far (the ring's next slot is seen % window)
        gens = [generator(s, f"novelty_ensemble/{j}") for s in seeds for j in range(members)]
        self.net = GroupMLP([obs_dim, hidden, hidden, act_dim], gens, tanh_output=True).to(device)
        self.opt = torch.optim.Adam(self.net.parameters(), lr=lr, foreach=True)
        self.stream = stream

    @staticmethod
    def batch_stream(seeds: tuple[int, ...], members: int, batch: int, chunk: int, device) -> Stream:
        """The members' minibatch draws, a stream of the run (checkpointed with the others)."""
        return Stream(seeds, "novelty_ensemble", (members, batch), "uniform", chunk, device, torch.float64)

    def actions(self, obs: torch.Tensor) -> torch.Tensor:
        """obs (E, obs_dim) -> every member's action (E, K, act_dim)."""
        x = obs.repeat_interleave(self.K, dim=0).unsqueeze(1)  # (E K, 1, obs_dim)
        return self.net(x).view(self.E, self.K, self.act_dim)

    @torch.no_grad()
    def disagreement(self, obs: torch.Tensor) -> torch.Tensor:
        """(E,): the members' action variance at each seed's state (population variance over members), averaged
        over action dimensions (ThriftyDAgger's novelty score)."""
        return self.actions(obs).var(dim=1, unbiased=False).mean(dim=1)

    def score(self, obs: torch.Tensor) -> torch.Tensor:
        """`disagreement(obs)`, the states kept as the newest of the window's (the rule pushes their scores)."""
        self.states[:, self.seen % self.states.shape[1]] = obs
        self.seen += 1
        return self.disagreement(obs)

    def due(self) -> bool:
        """Is the window to be rescored before this step's score (every RESCORE_EVERY steps)?"""
        return self.seen > 0 and self.seen % RESCORE_EVERY == 0

    @torch.no_grad()
    def rescore(self, window: torch.Tensor) -> torch.Tensor:
        """The rule's window (E, W), oldest first, -inf where empty, with every filled score replaced by the current
        members' score of the same state (the ring read oldest first lines up with the window's columns)."""
        W = self.states.shape[1]
        order = (torch.arange(W, device=window.device) + self.seen) % W
        states = self.states[:, order].repeat_interleave(self.K, dim=0)  # (E K, W, obs_dim)
        score = self.net(states).view(self.E, self.K, W, self.act_dim).var(dim=1, unbiased=False).mean(dim=2)
        return torch.where(window > float("-inf"), score, window)

    def learn(self, b_h: AdviceBuffer) -> None:
        """One Adam step of every member on the mean squared error to the advised actions of its own minibatch of
        its seed's B_h; a seed whose B_h is still empty takes no step (its loss is masked: zero gradient, and Adam
        from zero moments moves nothing)."""
        draws = self.stream.next()  # (E, K, batch)
        batch = draws.shape[2]
        obs, act = b_h.sample(draws.reshape(self.E, self.K * batch))  # (E, K batch, ...)
        pred = self.net(obs.reshape(self.E * self.K, batch, self.obs_dim))
        error = (pred - act.reshape(self.E * self.K, batch, self.act_dim)).square().mean(dim=(1, 2))
        known = (b_h.size > 0).to(error.dtype).repeat_interleave(self.K)
        loss = (error * known).sum()  # members' losses summed: each member's gradient is its own
        self.opt.zero_grad(set_to_none=True)
        loss.backward()
        self.opt.step()

    def state_dict(self) -> dict:
        return {"net": self.net.state_dict(), "opt": self.opt.state_dict(), "states": self.states.clone(),
                "seen": self.seen}

    def load_state_dict(self, state: dict) -> None:
        self.net.load_state_dict(state["net"])
        self.opt.load_state_dict(state["opt"])
        self.states, self.seen = state["states"].clone(), state["seen"]
