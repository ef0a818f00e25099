"""Two measurements behind docs/performance.md's "four changes", each variant against the shipped code in one process.

Usage: python scripts/lab/compiled_variants.py adam       # Adam's bias corrections inside vs outside the graph
       python scripts/lab/compiled_variants.py wrapper [--seeds 8] [--hidden 256] [--batch 256] [--dtype bfloat16]
                                                     # the update with inductor's Python vs C++ wrapper

`adam`: one compiled Adam step on one chunk's critic (2 seeds = 4 critic groups, Walker2d sizes) with
1 - beta^t computed inside the graph from the step count (inductor inlines the float64 pow into every
vectorised iteration) or passed in precomputed, as `CompiledUpdate` does. `wrapper`: the whole compiled
update with `cpp_wrapper` off (Python wrapper) and on (the shipped setting on CPU); `--hidden 8 --batch
8` leaves nothing but the per-call overhead. Both print medians of interleaved rounds and the largest
difference between the variants' results (0.0: the same numbers).
"""

import argparse
import statistics
import time

import torch

from qdp.config import make_config
from qdp.engine.compiled_update import adam_
from qdp.engine.update import TD3Learner


def interleaved(variants: dict, rounds: int = 10, calls: int = 20) -> dict:
    """Median ms per call of each zero-argument callable, the variants taking turns."""
    times = {name: [] for name in variants}
    for _ in range(rounds):
        for name, fn in variants.items():
            t = time.perf_counter()
            for _ in range(calls):
                fn()
            times[name].append((time.perf_counter() - t) / calls * 1e3)
    return {name: statistics.median(v) for name, v in times.items()}


def adam_experiment() -> None:
    shapes = [(4, 23, 256), (4, 1, 256), (4, 256, 256), (4, 1, 256), (4, 256, 1), (4, 1, 1)]
    grads = [torch.randn(s) for s in shapes]
    start = ([torch.randn(s) for s in shapes], [torch.zeros(s) for s in shapes], [torch.rand(s) for s in shapes])
    state = {name: tuple([t.clone() for t in ts] for ts in start) for name in ("inside", "outside")}
    counts = torch.tensor([5.0, 3.0], dtype=torch.float64)
    betas = torch.tensor([0.9, 0.999], dtype=torch.float64)

    def inside(p, m, v, counts):
        t = counts[0]
        adam_(p, grads, m, v, (1 - 0.9**t).float(), (1 - 0.999**t).float(), 1e-4, 0.9, 0.999, 1e-8)

    def outside(p, m, v, corrections):
        adam_(p, grads, m, v, corrections[0], corrections[1], 1e-4, 0.9, 0.999, 1e-8)

    fin = torch.compile(inside, fullgraph=True, dynamic=False)
    fout = torch.compile(outside, fullgraph=True, dynamic=False)
    variants = {"inside": lambda: fin(*state["inside"], counts),
                "outside": lambda: fout(*state["outside"], (1 - betas ** counts[0]).float())}
    for fn in variants.values():
        for _ in range(3):
            fn()
    diff = max((a - b).abs().max().item() for a, b in zip(state["inside"][0], state["outside"][0]))
    ms = interleaved(variants)
    n = sum(g.numel() for g in grads)
    print(f"Adam step of {n} parameters: corrections inside the graph {ms['inside'] * 1e3:.0f} us, "
          f"outside {ms['outside'] * 1e3:.0f} us; largest difference {diff}")


def wrapper_experiment(seeds: int, hidden: int, batch: int, dtype: str) -> None:
    obs_dim, act_dim = 17, 6
    learners = {}
    for name, cpp in (("python", False), ("cpp", True)):
        learner = TD3Learner(make_config({"method": "td3", "seeds": tuple(range(seeds)), "td3.hidden_dtype": dtype,
                                          "td3.compile": True, "td3.hidden": hidden, "td3.batch_size": batch}),
                             obs_dim, act_dim, torch.device("cpu"))
        learner.compiled._fn = torch.compile(learner.compiled._step, dynamic=False, fullgraph=True,
                                             options={"cpp_wrapper": cpp})
        learners[name] = learner
    data = (torch.randn(seeds, batch, obs_dim), torch.rand(seeds, batch, act_dim) * 2 - 1,
            torch.randn(seeds, batch), torch.randn(seeds, batch, obs_dim), torch.zeros(seeds, batch))
    noise = torch.randn(seeds, batch, act_dim) * 0.2
    for learner in learners.values():
        for _ in range(6):
            learner.update(data, noise)
    a, b = (list(x.critic.parameters()) + list(x.actor.parameters()) for x in learners.values())
    diff = max((p - q).abs().max().item() for p, q in zip(a, b))
    ms = interleaved({name: (lambda x=x: x.update(data, noise)) for name, x in learners.items()}, rounds=8)
    print(f"E={seeds} {dtype} hidden {hidden} batch {batch}: Python wrapper {ms['python']:.3f} ms, "
          f"C++ wrapper {ms['cpp']:.3f} ms per update; largest difference {diff}")


parser = argparse.ArgumentParser()
parser.add_argument("experiment", choices=("adam", "wrapper"))
parser.add_argument("--seeds", type=int, default=8)
parser.add_argument("--hidden", type=int, default=256)
parser.add_argument("--batch", type=int, default=256)
parser.add_argument("--dtype", default="bfloat16")
parser.add_argument("--threads", type=int, default=2)
args = parser.parse_args()
torch.set_num_threads(args.threads)
if args.experiment == "adam":
    adam_experiment()
else:
    wrapper_experiment(args.seeds, args.hidden, args.batch, args.dtype)
