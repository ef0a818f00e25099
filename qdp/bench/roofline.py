"""The roofline of `qdp bench`: the FLOPs of one TD3 update from the layer sizes, and this machine's matrix-product
rate."""

from __future__ import annotations

import statistics
import time


def update_flops(obs_dim: int, act_dim: int, hidden: int, batch: int, policy_delay: int) -> float:
    """FLOPs of one TD3 update per seed (2 per multiply-add; backward = 2x forward).

    Critic step: target actor + two target critics forward, two critics forward and backward.
    Actor step (every `policy_delay`): actor forward and backward, Q1 forward and input-gradient backward.
    """
    def mlp(sizes):
        return 2 * batch * sum(a * b for a, b in zip(sizes[:-1], sizes[1:]))

    actor = mlp([obs_dim, hidden, hidden, act_dim])
    critic = mlp([obs_dim + act_dim, hidden, hidden, 1])
    critic_step = actor + 2 * critic + 2 * critic * 3
    actor_step = actor * 3 + critic * 2
    return critic_step + actor_step / policy_delay


def matmul_gflops(threads: int, size: int = 1024, repeats: int = 20, dtype: str = "float32") -> float:
    """Matrix-product rate (GFLOP/s) in `dtype`, median of `repeats` products of two size x size matrices.

    bfloat16 measures the AMX tiles (float32 accumulation) that the fast path's hidden products use.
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
