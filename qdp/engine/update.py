"""The TD3 update step (docs/method.md §3) with the optional advantage loss (paper eq. 9), batched over seeds.

Losses are summed over seeds (each seed's loss is a mean over its batch), so seed k's gradients
come from seed k's data only and equal what a run of seed k alone computes.
"""

from __future__ import annotations

import copy
import sys

import torch

from qdp.config import RunConfig
from qdp.engine import objectives
from qdp.engine.allocator import keep_freed_memory
from qdp.engine.networks import Actor, TwinCritic
from qdp.engine.objectives import Nets
from qdp.engine.rng import generator

NO_BF16 = ("td3.hidden_dtype: this CPU ({capability}) has no native bfloat16 matmul (it would be emulated, ~30x "
           "slower); running float32 instead. Set td3.hidden_dtype=float32 to silence this.")
"""The one line a run prints when it falls back from bfloat16 to float32."""


def native_bf16(device: torch.device) -> bool:
    """Whether bfloat16 matmuls run natively on `device` (oneDNN's check on CPU: AVX-512 or AMX; any CUDA GPU)."""
    if torch.device(device).type != "cpu":
        return True
    try:
        return bool(torch.ops.mkldnn._is_mkldnn_bf16_supported())
    except (AttributeError, RuntimeError):  # an unknown build: keep what the config asks for
        return True


class TD3Learner:
    """Actor, twin critics, their targets and optimisers for E seeds.

    `hidden_dtype` is the precision the networks run in: the config's, except bfloat16 on a CPU without native
    bf16, which runs float32 and says so (runs record it in config.json under `effective`).
    """

    _PARTS = ("actor", "critic", "actor_target", "critic_target", "actor_opt", "critic_opt")

    def __init__(self, config: RunConfig, obs_dim: int, act_dim: int, device: torch.device):
        td3 = config.td3
        self.config = config
        keep_freed_memory()  # each update reuses the memory the last one freed (no page faults; qdp.engine.allocator)
        gens = [generator(s, "init") for s in config.seeds]
        self.hidden_dtype = td3.hidden_dtype
        if self.hidden_dtype == "bfloat16" and not native_bf16(device):
            print(f"qdp: {NO_BF16.format(capability=torch.backends.cpu.get_cpu_capability())}", file=sys.stderr,
                  flush=True)
            self.hidden_dtype = "float32"
        low = {"float32": torch.float32, "bfloat16": torch.bfloat16}[self.hidden_dtype]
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
            from qdp.engine.compiled_update import NO_COMPILER, CompiledUpdate, missing_compiler

            why = missing_compiler() if torch.device(device).type == "cpu" else None
            if why is None:
                self.compiled = CompiledUpdate(self)
            else:
                print(f"qdp: {NO_COMPILER.format(why=why)}", file=sys.stderr, flush=True)

    def effective(self) -> dict:
        """What the run computes with, where it can differ from the config (a fallback)."""
        return {"td3.hidden_dtype": self.hidden_dtype, "td3.compile": self.compiled is not None}

    def nets(self, detach: bool = False) -> Nets:
        """The four networks' parameter lists (detached aliases for the compiled path)."""
        lists = [m.parameter_list() for m in (self.actor, self.critic, self.actor_target, self.critic_target)]
        if detach:
            lists = [[p.detach() for p in ps] for ps in lists]
        return Nets(self.actor, self.critic, *lists)

    def learn(self, buffer, b_h, streams) -> None:
        """One update from the run's buffers: sample B (and B_h), draw the target-smoothing noise, `update`.

        buffer: B (qdp.engine.buffers.ReplayBuffer); b_h: B_h or None (no advantage loss); streams: the run's
        random streams (`batch`, `smoothing`, `human_batch`).
        """
        td3 = self.config.td3
        batch = buffer.sample(streams["batch"].next())
        noise = streams["smoothing"].next() * td3.target_noise  # N(0, 1) draws scaled to sigma_target
        advised = None
        if b_h is not None:
            obs_h, act_h = b_h.sample(streams["human_batch"].next())
            advised = (obs_h, act_h, b_h.size >= td3.batch_size)  # eq. 9 only once |B_h| >= batch
        self.update(batch, noise, advised)

    def update(self, batch, smoothing_noise, advised=None) -> None:
        """One TD3 update (qdp.engine.objectives.update): a critic step and, every policy_delay updates, an actor
        step and the target updates.

        batch: (obs, act, rew, next_obs, term) from B, each (E, B, ...); smoothing_noise (E, B, act_dim);
        advised: None or (obs_h, act_h, active) from B_h with active (E,) bool.
        """
        self.updates += 1
        with_actor = self.updates % self.config.td3.policy_delay == 0
        if self.compiled is not None:  # the default path: the same `step` as one compiled call
            self.td_loss = self.compiled(batch, smoothing_noise, advised, with_actor)
            return  # (td_loss is read by the trainer's non-finite guard at episode ends)
        self.td_loss = objectives.update(self.nets(), batch, smoothing_noise, advised, with_actor, self.config,
                                         self._descend)

    def _descend(self, name: str, objective, nets: Nets, *args):
        """One torch.optim.Adam step on the `name` network ("critic" or "actor") down `objective`'s gradient."""
        loss, aux = objective(getattr(nets, f"{name}_params"), nets, *args)
        opt = getattr(self, f"{name}_opt")
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        return aux

    def state_dict(self) -> dict:
        return {name: getattr(self, name).state_dict() for name in self._PARTS} | {"updates": self.updates}

    def load_state_dict(self, state: dict) -> None:
        for name in self._PARTS:
            getattr(self, name).load_state_dict(state[name])
        self.updates = state["updates"]
        if self.compiled is not None:
            self.compiled.reset()  # the optimisers' state tensors were replaced
