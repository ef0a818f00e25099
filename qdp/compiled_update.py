"""`td3.compile`: the whole TD3 update (both losses, their gradients, Adam and Polyak) as one compiled call.

Eager PyTorch spends about as long dispatching the update's ~150 small operators and running its
elementwise passes as it spends in the matrix products (docs/performance.md). Here one function does
the whole step with `torch.func.grad` instead of `backward()`, so `torch.compile` sees one graph and
fuses the elementwise work around the products. It computes what `TD3Learner.update` computes: the
same objectives (`critic_objective`, `actor_objective`) and torch.optim.Adam's arithmetic on the
optimisers' own state tensors, so checkpoints are the same and a run can switch paths on resume.
Two graphs are compiled per process (critic-only steps and critic + actor + target steps).
"""

from __future__ import annotations

import torch

from qdp.update import actor_objective, critic_objective, polyak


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


class CompiledUpdate:
    """Callable `(batch, smoothing_noise, advised, with_actor) -> per-seed TD loss` for one TD3Learner."""

    def __init__(self, learner, compile: bool = True):
        self.learner = learner
        self._fn = torch.compile(self._step, dynamic=False, fullgraph=True) if compile else self._step
        self.reset()

    def reset(self) -> None:
        """Forget the state tensors (after the learner's optimisers loaded a state dict)."""
        self._built = False

    def _build(self) -> None:
        learner = self.learner
        self._nets = learner.nets(detach=True)
        self._adam = {}
        for name, opt, module in (("actor", learner.actor_opt, learner.actor),
                                  ("critic", learner.critic_opt, learner.critic)):
            group = opt.param_groups[0]
            exp_avg, exp_avg_sq, steps = adam_state(opt, module.parameter_list())
            self._adam[name] = (exp_avg, exp_avg_sq, steps)
            setattr(self, f"_{name}_hyper", (group["lr"], *group["betas"], group["eps"]))
        # the step counts again, on the networks' device, so the bias corrections need no host-to-device
        # copy per update (float64, as torch computes them in Python floats)
        counts = [int(self._adam[name][2][0].item()) for name in ("critic", "actor")]
        self._counts = torch.tensor(counts, dtype=torch.float64, device=self._nets.critic_params[0].device)
        self._built = True

    def __call__(self, batch, smoothing_noise, advised, with_actor: bool) -> torch.Tensor:
        if not self._built:
            self._build()
        # the optimisers' own step counts (host tensors, as torch keeps them): what a checkpoint saves
        torch._foreach_add_(self._adam["critic"][2] + (self._adam["actor"][2] if with_actor else []), 1.0)
        return self._fn(self._nets, self._adam["actor"][:2], self._adam["critic"][:2], self._counts, batch,
                        smoothing_noise, advised, with_actor)

    def _step(self, nets, actor_adam, critic_adam, counts, batch, smoothing_noise, advised,
              with_actor: bool) -> torch.Tensor:
        """counts: the steps the critic's and the actor's Adam have taken (float64, updated here)."""
        config = self.learner.config
        grads, per_seed = torch.func.grad(critic_objective, has_aux=True)(
            nets.critic_params, nets, batch, smoothing_noise, advised, config)
        with torch.no_grad():
            counts[0] += 1
            adam_(nets.critic_params, grads, *critic_adam, *self._bias(counts[0], self._critic_hyper),
                  *self._critic_hyper)
        if with_actor:
            grads = torch.func.grad(actor_objective)(nets.actor_params, nets, batch[0])
            with torch.no_grad():
                counts[1] += 1
                adam_(nets.actor_params, grads, *actor_adam, *self._bias(counts[1], self._actor_hyper),
                      *self._actor_hyper)
                polyak(nets.critic_target_params, nets.critic_params, config.td3.tau)
                polyak(nets.actor_target_params, nets.actor_params, config.td3.tau)
        return per_seed

    @staticmethod
    def _bias(t: torch.Tensor, hyper: tuple) -> tuple[torch.Tensor, torch.Tensor]:
        """1 - beta1^t and 1 - beta2^t (float32) for Adam's step t."""
        _, beta1, beta2, _ = hyper
        return (1 - beta1**t).float(), (1 - beta2**t).float()
