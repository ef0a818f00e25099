"""The roofline of `qdp bench`: the FLOPs of one TD3 update from the layer sizes (split into the products that the
default path runs in bfloat16 and the rest), this machine's matrix-product rates, and the updates per second they
allow for a row's precision."""

from __future__ import annotations

import statistics
import time

ADVANTAGE_CRITICS = {None: 0, "q1": 1, "both": 2}
"""Critics in the advantage loss (paper eq. 9) by `advice.advantage_critics`; None: no advantage loss (TD3, PHRL)."""


def update_flops(obs_dim: int, act_dim: int, hidden: int, batch: int, policy_delay: int,
                 advantage: str | None = None, part: str = "all") -> float:
    """FLOPs of one TD3 update per seed (2 per multiply-add; backward = 2x forward).

    Critic step: target actor + two target critics forward, two critics forward and backward.
    Actor step (every `policy_delay`): actor forward and backward, Q1 forward and input-gradient backward.
    advantage ("q1" or "both", QDP-HRL's eq. 9 on a B_h batch): the actor forward on B_h, and the advantage's
    critics forward and backward over both halves (Q(s, a_h) and Q(s, pi(s)): 2 x batch rows).
    part: "all", or "hidden": only the hidden x hidden products (what `td3.hidden_dtype=bfloat16` rounds).
    """
    def mlp(sizes):
        layers = list(zip(sizes[:-1], sizes[1:]))
        if part == "hidden":
            layers = layers[1:-1]
        return 2 * batch * sum(a * b for a, b in layers)

    actor = mlp([obs_dim, hidden, hidden, act_dim])
    critic = mlp([obs_dim + act_dim, hidden, hidden, 1])
    critic_step = actor + 2 * critic + 2 * critic * 3
    actor_step = actor * 3 + critic * 2
    advantage_step = (actor + ADVANTAGE_CRITICS[advantage] * 2 * critic * 3) if advantage else 0
    return critic_step + advantage_step + actor_step / policy_delay


def roofline(flops: float, hidden_flops: float, gflops: float, gflops_bf16: float, dtype: str) -> float:
    """Updates per second per process if every product ran at the measured matmul rate of its precision.

    float32: all `flops` at `gflops`; bfloat16 (the default path): `hidden_flops` at `gflops_bf16`, the rest (input
    and output layers) at `gflops`.
    """
    if dtype == "float32":
        return gflops * 1e9 / flops
    return 1.0 / ((flops - hidden_flops) / (gflops * 1e9) + hidden_flops / (gflops_bf16 * 1e9))


def matmul_gflops(threads: int, size: int = 1024, repeats: int = 20, dtype: str = "float32") -> float:
    """Matrix-product rate (GFLOP/s) in `dtype`, median of `repeats` products of two size x size matrices.

    bfloat16 measures the AMX tiles or AVX-512 bf16 dot products (float32 accumulation) that the fast path's hidden
    products use.
    """
    import torch

    torch.set_num_threads(threads)
    low = getattr(torch, dtype)
    a, b = torch.randn(size, size).to(low), torch.randn(size, size).to(low)
    for _ in range(3):
        a @ b
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        a @ b
        times.append(time.perf_counter() - t)
    return 2 * size**3 / statistics.median(times) / 1e9
