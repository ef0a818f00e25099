"""Where one TD3 update's time goes: `TD3Learner.learn` (sampling B and B_h, the target noise, the update) under the
torch profiler, Walker2d sizes, batch 256, buffers of `--fill` random transitions.

Usage: python scripts/lab/profile_update.py [--seeds E] [--threads T] [--dtype float32|bfloat16] [--compile]
                                        [--method td3|qdp-hrl] [--hidden H] [--batch B] [--kernels]
--kernels (with --compile): inductor's per-kernel profile, one row per generated kernel instead of one per compiled
graph, and a table by kind (matrix products, Adam, Polyak, casts, elementwise, sampling, ...) that says which
share of the update's time it accounts for. --hidden 8 --batch 8: what is left is the per-update dispatch cost.
"""

import argparse
import statistics
import time

import torch
from torch.profiler import ProfilerActivity, profile

from qdp.config import make_config
from qdp.engine.buffers import AdviceBuffer, ReplayBuffer
from qdp.engine.rng import training_streams
from qdp.engine.update import TD3Learner

KINDS = (  # (kind, test on an event's name), first match wins; inductor names a kernel after the ops it fuses
    ("matrix products (oneDNN bmm, baddbmm)", lambda n: any(m in n for m in (
        "aten::bmm", "aten::baddbmm", "aten::mm", "aten::addmm", "aten::matmul", "_bmm_out", "_baddbmm_out",
        "_mm_out", "_addmm_out", "mkldnn"))),
    ("Adam (and what fuses with it)", lambda n: "cpp_fused" in n and ("sqrt" in n or "addcmul" in n)),
    ("Polyak", lambda n: "cpp_fused" in n and "lerp" in n),
    ("fused elementwise: ReLU, backward, bias, bf16 casts, losses", lambda n: "cpp_fused" in n),
    ("sampling B and B_h (index)", lambda n: n.startswith(("aten::index", "aten::gather"))),
    ("other eager ops: noise, step counts, views, copies", lambda n: n.startswith("aten::")),
    ("graph calls: dynamo guards, wrappers", lambda n: any(m in n for m in (
        "Torch-Compiled Region", "CompiledFxGraph", "TorchDynamo", "AOTDispatcher", "Pregraph", "Guard",
        "CompiledFunction", "aoti_", "inductor")))
)


def kind_of(name: str) -> str:
    return next((kind for kind, test in KINDS if test(name)), "other")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--dtype", default="float32")
    ap.add_argument("--compile", action="store_true", help="td3.compile (the compiled update)")
    ap.add_argument("--method", default="td3", help="td3 or qdp-hrl (the advantage loss on a B_h batch)")
    ap.add_argument("--hidden", type=int, default=256)
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--fill", type=int, default=100_000, help="transitions in B (and B_h) per seed")
    ap.add_argument("--updates", type=int, default=50, help="updates profiled (and timed, 5 times)")
    ap.add_argument("--kernels", action="store_true", help="inductor's per-kernel profiling (with --compile)")
    args = ap.parse_args()
    if args.kernels:
        from torch._inductor import config as inductor_config

        inductor_config.cpp.enable_kernel_profile = True
    torch.set_num_threads(args.threads)
    E, B, obs_dim, act_dim = args.seeds, args.batch, 17, 6
    config = make_config({"method": args.method, "seeds": tuple(range(E)), "td3.hidden_dtype": args.dtype,
                          "td3.compile": args.compile, "td3.hidden": args.hidden, "td3.batch_size": B,
                          "threads": args.threads})
    dev = torch.device("cpu")
    learner = TD3Learner(config, obs_dim, act_dim, dev)
    streams = training_streams(config.seeds, act_dim, B, config.rng_chunk, dev)
    buffer = ReplayBuffer(E, args.fill, obs_dim, act_dim, dev)
    buffer.obs.normal_(), buffer.next_obs.normal_(), buffer.act.uniform_(-1, 1), buffer.rew.normal_()
    buffer.ptr, buffer.size = 0, args.fill
    human = None
    if config.advice.advantage_loss:
        human = AdviceBuffer(E, args.fill, obs_dim, act_dim, dev)
        human.obs.normal_(), human.act.uniform_(-1, 1)
        human.size.fill_(args.fill)

    def learn(n):
        for _ in range(n):
            learner.learn(buffer, human, streams)

    learn(20)  # compiling, the first calls
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        learn(args.updates)
    events = prof.key_averages()
    print(events.table(sort_by="self_cpu_time_total", row_limit=40 if args.kernels else 15))
    times = []
    for _ in range(5):
        t = time.perf_counter()
        learn(args.updates)
        times.append((time.perf_counter() - t) / args.updates * 1e3)
    total_ms = sum(e.self_cpu_time_total for e in events) / 1e3 / args.updates
    per_kind: dict[str, float] = {}
    for e in events:
        per_kind[kind_of(e.key)] = per_kind.get(kind_of(e.key), 0.0) + e.self_cpu_time_total / 1e3 / args.updates
    print(f"{args.method}, E={E}, {args.dtype}, {'compiled' if args.compile else 'eager'}, {args.threads} threads: "
          f"{statistics.median(times):.2f} ms per update without the profiler (median of 5 x {args.updates}); "
          f"{total_ms:.2f} ms of main-thread CPU per update under it")
    print(f"{'kind':34s} {'ms/update':>10s} {'share':>7s}")
    for kind, ms in sorted(per_kind.items(), key=lambda kv: -kv[1]):
        print(f"{kind:34s} {ms:10.3f} {ms / total_ms:7.1%}")
    print(f"{'accounted by kind (not other)':34s} {total_ms - per_kind.get('other', 0.0):10.3f} "
          f"{1 - per_kind.get('other', 0.0) / total_ms:7.1%}")


if __name__ == "__main__":
    main()
