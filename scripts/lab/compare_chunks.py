"""Compiled update time per `td3.compile_chunk`, the variants interleaved in one process (Walker2d sizes).

Usage: python scripts/lab/compare_chunks.py [--dtype float32|bfloat16] [--seeds E] [--threads T] [--chunks 0,1,2,4]
Chunk 0 here means all seeds in one call (the config's 0 picks by dtype on CPU: `chunk_size`).
Prints the median ms per update of 8 rounds of 20 updates each; the variants take turns so a drift of
the machine's speed hits them alike.
"""

import argparse
import statistics
import time

import torch

from qdp.config import make_config
from qdp.engine.update import TD3Learner

parser = argparse.ArgumentParser()
parser.add_argument("--dtype", default="bfloat16")
parser.add_argument("--seeds", type=int, default=8)
parser.add_argument("--threads", type=int, default=2)
parser.add_argument("--chunks", default="0,1,2,4")
args = parser.parse_args()
torch.set_num_threads(args.threads)
E, B, obs_dim, act_dim = args.seeds, 256, 17, 6
chunks = [int(c) for c in args.chunks.split(",")]
learners = {c: TD3Learner(make_config({"method": "td3", "seeds": tuple(range(E)), "td3.hidden_dtype": args.dtype,
                                       "td3.compile": True, "td3.compile_chunk": c or E}),
                          obs_dim, act_dim, torch.device("cpu")) for c in chunks}
batch = (torch.randn(E, B, obs_dim), torch.rand(E, B, act_dim) * 2 - 1, torch.randn(E, B),
         torch.randn(E, B, obs_dim), torch.zeros(E, B))
noise = torch.randn(E, B, act_dim) * 0.2
for learner in learners.values():  # compiles both graphs of each chunk size
    for _ in range(6):
        learner.update(batch, noise)
times = {c: [] for c in chunks}
for _ in range(8):
    for c, learner in learners.items():
        t = time.perf_counter()
        for _ in range(20):
            learner.update(batch, noise)
        times[c].append((time.perf_counter() - t) / 20 * 1e3)
print(f"{args.dtype}, E={E}, {args.threads} threads: " + ", ".join(
    f"chunk {c or 'all'} {statistics.median(v):.2f} ms" for c, v in times.items()) + " per update")
