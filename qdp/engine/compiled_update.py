"""`td3.compile`: the whole TD3 update (both losses, their gradients, Adam and Polyak) as one compiled call.

Eager PyTorch spends about as long dispatching the update's ~150 small operators and running its
elementwise passes as it spends in the matrix products (docs/performance.md). Here one function does
the whole step with `torch.func.grad` instead of `backward()`, so `torch.compile` sees one graph and
fuses the elementwise work around the products. It computes what `TD3Learner.update` computes: the
same `qdp.engine.objectives.update` (critic, actor, targets; the same objectives) with torch.optim.Adam's
arithmetic on the optimisers' own state tensors, so checkpoints are the same and a run can switch paths on resume.
Two graphs are compiled per process (critic-only steps and critic + actor + target steps). Adam's
bias corrections are computed once per update outside them (inside, inductor recomputed the float64
power in every vectorised iteration of the Adam kernels).

`td3.compile_chunk` = C runs the update C seeds at a time, on views of the same parameter and state
tensors: seeds never interact in an update, so the arithmetic per seed is the same, and the
activations of a small chunk stay in the core's cache between the graph's kernels.
"""

from __future__ import annotations

import torch

from qdp.engine import objectives


def adam_(params, grads, exp_avg, exp_avg_sq, bias1, bias2, lr: float, beta1: float, beta2: float,
          eps: float) -> None:
    """torch.optim.Adam's update (no weight decay, no amsgrad), in place; the caller counts the step.

    bias1, bias2: 0-d tensors 1 - beta1^t and 1 - beta2^t for the step t being taken.
    """
    for p, g, m, v in zip(params, grads, exp_avg, exp_avg_sq):
        m.lerp_(g, 1 - beta1)
        v.mul_(beta2).addcmul_(g, g, value=1 - beta2)
        denom = (v.sqrt() / bias2.sqrt()).add_(eps)
        p.sub_(m / denom * (lr / bias1))


def adam_state(opt: torch.optim.Adam, params: list[torch.Tensor]) -> tuple[list, list, list]:
    """(exp_avg, exp_avg_sq, step) lists of `opt` for `params`, created as torch.optim.Adam (foreach) creates them.

    The step counts stay host tensors, as torch keeps them for a non-capturable Adam, so either path can
    resume the other's checkpoint on any device.
    """
    group = opt.param_groups[0]
    if group["weight_decay"] or group["amsgrad"] or group["maximize"] or len(opt.param_groups) != 1:
        raise ValueError("the compiled update implements plain Adam only")
    for p in params:
        state = opt.state[p]
        if not state:
            state["step"] = torch.tensor(0.0, dtype=torch.float32)
            state["exp_avg"] = torch.zeros_like(p, memory_format=torch.preserve_format)
            state["exp_avg_sq"] = torch.zeros_like(p, memory_format=torch.preserve_format)
    states = [opt.state[p] for p in params]
    return [s["exp_avg"] for s in states], [s["exp_avg_sq"] for s in states], [s["step"] for s in states]


NO_COMPILER = ("td3.compile: no C++ compiler found ({why}); running the eager update instead (same results up to "
               "rounding, slower). For the fast path install one (`apt-get install g++`, or set CXX).")
"""The one line a run prints when it falls back to the eager update."""


def missing_compiler() -> str | None:
    """Why torch.compile's CPU backend can not build kernels here (inductor's own compiler search), or None."""
    from torch._inductor import config as inductor_config
    from torch._inductor import cpp_builder

    try:
        cpp_builder.get_cpp_compiler()
    except Exception:  # inductor raises InvalidCxxCompiler; anything else means it can not build either
        candidates = [c for c in inductor_config.cpp.cxx if c] if isinstance(inductor_config.cpp.cxx, tuple) \
            else [inductor_config.cpp.cxx]
        return f"tried {', '.join(map(str, candidates))}"
    return None


CPU_CHUNK = {"float32": 2, "bfloat16": 4}
"""Most seeds per compiled call on CPU when `td3.compile_chunk` is 0, by `td3.hidden_dtype` (docs/performance.md)."""


def chunk_size(seeds: int, device_type: str, hidden_dtype: str, chunk: int = 0) -> int:
    """Seeds per compiled call: `chunk` if set, else all seeds off CPU, else CPU_CHUNK's most in calls of even size.

    E.g. bfloat16 on CPU: 5 seeds as 3 + 2 (not 4 + 1), 6 as 3 + 3, 8 as 4 + 4.
    """
    if chunk:
        return chunk
    if device_type != "cpu":
        return seeds
    calls = -(-seeds // CPU_CHUNK[hidden_dtype])
    return -(-seeds // calls)


class CompiledUpdate:
    """Callable `(batch, smoothing_noise, advised, with_actor) -> per-seed TD loss` for one TD3Learner."""

    def __init__(self, learner, compile: bool = True):
        self.learner = learner
        self._fn = self._step
        if compile:
            device = learner.actor.weights[0].device
            # on CPU inductor's C++ wrapper calls the graph's kernels with less overhead per call than its
            # Python wrapper (same kernels, same numbers; docs/performance.md)
            options = {"cpp_wrapper": True} if device.type == "cpu" else None
            self._fn = torch.compile(self._step, dynamic=False, fullgraph=True, options=options)
            # dynamo keeps at most `recompile_limit` graphs per function, shared by all learners of a process
            # (two per chunk size: a test or notebook with several learners passes dynamo's default of 8)
            torch._dynamo.config.recompile_limit = max(torch._dynamo.config.recompile_limit, 64)
        self.reset()

    def reset(self) -> None:
        """Forget the state tensors (after the learner's optimisers loaded a state dict)."""
        self._built = False

    def _build(self) -> None:
        learner = self.learner
        nets = learner.nets(detach=True)
        adam = {}
        for name, opt, module in (("actor", learner.actor_opt, learner.actor),
                                  ("critic", learner.critic_opt, learner.critic)):
            group = opt.param_groups[0]
            adam[name] = adam_state(opt, module.parameter_list())
            setattr(self, f"_{name}_hyper", (group["lr"], *group["betas"], group["eps"]))
        self._host_steps = adam["critic"][2], adam["actor"][2]
        # the step counts again, on the networks' device, so the bias corrections need no host-to-device
        # copy per update (float64, as torch computes them in Python floats)
        counts = [int(steps[0].item()) for steps in self._host_steps]
        device = nets.critic_params[0].device
        self._counts = torch.tensor(counts, dtype=torch.float64, device=device)
        self._increments = {False: torch.tensor([1.0, 0.0], dtype=torch.float64, device=device),
                            True: torch.tensor([1.0, 1.0], dtype=torch.float64, device=device)}
        # (critic, actor) x (beta1, beta2): Adam's bias corrections 1 - beta^t are computed from these once
        # per update, outside the compiled graph: inside it inductor inlines the float64 pow into every
        # vectorised iteration of the Adam kernels, which then ran 2.5x slower (docs/performance.md)
        self._betas = torch.tensor([self._critic_hyper[1:3], self._actor_hyper[1:3]], dtype=torch.float64,
                                   device=device)
        # per chunk: (seed slice, its views of the parameters and of Adam's moments); critic tensors hold
        # two groups per seed
        seeds = len(learner.config.seeds)
        td3 = learner.config.td3
        size = chunk_size(seeds, device.type, learner.hidden_dtype, td3.compile_chunk)
        self._chunks = []
        for a in range(0, seeds, size):
            one, two = slice(a, min(a + size, seeds)), slice(2 * a, 2 * min(a + size, seeds))
            chunk_nets = nets._replace(actor_params=[p[one] for p in nets.actor_params],
                                       critic_params=[p[two] for p in nets.critic_params],
                                       actor_target_params=[p[one] for p in nets.actor_target_params],
                                       critic_target_params=[p[two] for p in nets.critic_target_params])
            self._chunks.append((one, chunk_nets, [[t[one] for t in ts] for ts in adam["actor"][:2]],
                                 [[t[two] for t in ts] for ts in adam["critic"][:2]]))
        self._built = True

    def __call__(self, batch, smoothing_noise, advised, with_actor: bool) -> torch.Tensor:
        if not self._built:
            self._build()
        # the optimisers' own step counts (host tensors, as torch keeps them): what a checkpoint saves
        critic_steps, actor_steps = self._host_steps
        torch._foreach_add_(critic_steps + (actor_steps if with_actor else []), 1.0)
        self._counts += self._increments[with_actor]
        corrections = (1 - self._betas ** self._counts.unsqueeze(1)).float()
        losses = []
        for seeds, nets, actor_adam, critic_adam in self._chunks:
            part = advised if advised is None else tuple(t[seeds] for t in advised)
            losses.append(self._fn(nets, actor_adam, critic_adam, corrections, tuple(t[seeds] for t in batch),
                                   smoothing_noise[seeds], part, with_actor))
        return losses[0] if len(losses) == 1 else torch.cat(losses)

    def warm_up(self, obs_dim: int, act_dim: int, advised: bool) -> None:
        """Compile the update's graphs now (with and without the actor step; `advised`: with a B_h batch), on copies
        of the networks and of Adam's state and on a batch of zeros: no number of the run changes, and the first
        real update finds them compiled. (A person's run calls it before the window opens.)"""
        if self._fn is self._step:
            return
        if not self._built:
            self._build()
        batch_size = self.learner.config.td3.batch_size
        sizes = {}
        for seeds, nets, actor_adam, critic_adam in self._chunks:
            sizes.setdefault(seeds.stop - seeds.start, (nets, actor_adam, critic_adam))
        for e, (nets, actor_adam, critic_adam) in sizes.items():
            def copy(tensors):
                return [t.detach().clone() for t in tensors]

            fake = nets._replace(**{f: copy(getattr(nets, f)) for f in nets._fields if f.endswith("_params")})
            ref = nets.actor_params[0]
            zeros = (torch.zeros(e, batch_size, obs_dim, device=ref.device),
                     torch.zeros(e, batch_size, act_dim, device=ref.device),
                     torch.zeros(e, batch_size, device=ref.device),
                     torch.zeros(e, batch_size, obs_dim, device=ref.device),
                     torch.zeros(e, batch_size, device=ref.device))
            noise = torch.zeros(e, batch_size, act_dim, device=ref.device)
            b_h = (torch.zeros_like(zeros[0]), torch.zeros_like(zeros[1]),  # (no input aliases another: dynamo
                     torch.zeros(e, dtype=torch.bool, device=ref.device)) if advised else None  # guards on it)
            corrections = torch.ones(2, 2, device=ref.device)
            for with_actor in (False, True):
                self._fn(fake, [copy(m) for m in actor_adam], [copy(m) for m in critic_adam], corrections, zeros,
                         noise, b_h, with_actor)

    def _step(self, nets, actor_adam, critic_adam, corrections, batch, smoothing_noise, advised,
              with_actor: bool) -> torch.Tensor:
        """One chunk of seeds through `objectives.update`; corrections (2, 2) float32: 1 - beta1^t, 1 - beta2^t (rows:
        critic, actor)."""
        adam = {"critic": (critic_adam, corrections[0], self._critic_hyper),
                "actor": (actor_adam, corrections[1], self._actor_hyper)}

        def descend(name, objective, *args):  # torch.func.grad + Adam's arithmetic on the optimiser's state
            params, (moments, bias, hyper) = getattr(nets, f"{name}_params"), adam[name]
            grads, aux = torch.func.grad(objective, has_aux=True)(params, *args)
            with torch.no_grad():
                adam_(params, grads, *moments, bias[0], bias[1], *hyper)
            return aux

        return objectives.update(nets, batch, smoothing_noise, advised, with_actor, self.learner.config, descend)
