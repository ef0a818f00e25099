"""Where one TD3 update's time goes: torch profiler table of 50 updates (Walker2d sizes, batch 256).

Usage: python scripts/lab/profile_update.py [--seeds E] [--threads T] [--dtype float32|bfloat16] [--compile]
                                        [--hidden H] [--batch B] [--kernels]
(--hidden 8 --batch 8: what is left is the per-update dispatch cost; --kernels with --compile: one row per
generated kernel instead of one per compiled graph.)
"""

import argparse
import statistics
import time

import torch
from torch.profiler import ProfilerActivity, profile

from qdp.config import make_config
from qdp.engine.update import TD3Learner

parser = argparse.ArgumentParser()
parser.add_argument("--seeds", type=int, default=1)
parser.add_argument("--threads", type=int, default=1)
parser.add_argument("--dtype", default="float32")
parser.add_argument("--compile", action="store_true", help="td3.compile (the compiled update)")
parser.add_argument("--hidden", type=int, default=256)
parser.add_argument("--batch", type=int, default=256)
parser.add_argument("--kernels", action="store_true", help="inductor's per-kernel profiling (with --compile)")
args = parser.parse_args()
if args.kernels:
    import torch._inductor.config

    torch._inductor.config.cpp.enable_kernel_profile = True
torch.set_num_threads(args.threads)
E, B, obs_dim, act_dim = args.seeds, args.batch, 17, 6
learner = TD3Learner(make_config({"method": "td3", "seeds": tuple(range(E)), "td3.hidden_dtype": args.dtype,
                                  "td3.compile": args.compile, "td3.hidden": args.hidden,
                                  "td3.batch_size": B}),
                     obs_dim, act_dim, torch.device("cpu"))
batch = (torch.randn(E, B, obs_dim), torch.rand(E, B, act_dim) * 2 - 1, torch.randn(E, B),
         torch.randn(E, B, obs_dim), torch.zeros(E, B))
noise = torch.randn(E, B, act_dim) * 0.2
for _ in range(20):
    learner.update(batch, noise)
with profile(activities=[ProfilerActivity.CPU]) as prof:
    for _ in range(50):
        learner.update(batch, noise)
print(prof.key_averages().table(sort_by="self_cpu_time_total", row_limit=40 if args.kernels else 15))
times = []
for _ in range(5):
    t = time.perf_counter()
    for _ in range(50):
        learner.update(batch, noise)
    times.append((time.perf_counter() - t) / 50 * 1e3)
print(f"{statistics.median(times):.2f} ms per update without the profiler (median of 5 x 50 updates)")
total_ms = sum(e.self_cpu_time_total for e in prof.key_averages()) / 1e3
print(f"{total_ms / 50:.2f} ms of CPU time per update (main thread, under the profiler)")
