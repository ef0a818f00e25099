"""Peak memory of a training process per seed with full 10^6 buffers (issue 3, item 4).

Builds the learner and buffers of a Walker2d run (paper sizes: 2x256 nets, batch 256, B of 10^6 and,
for QDP-HRL, B_h of 10^6), writes every slot so the pages are resident, runs 50 updates, and reports
the process's peak resident memory (ru_maxrss) and the part the buffers account for.

Usage: python scripts/lab/measure_memory.py --seeds 1 [--advice]   (one configuration per process)
"""

import argparse
import resource

import torch

from qdp.config import make_config
from qdp.engine.buffers import AdviceBuffer, ReplayBuffer
from qdp.engine.update import TD3Learner

parser = argparse.ArgumentParser()
parser.add_argument("--seeds", type=int, default=1)
parser.add_argument("--capacity", type=int, default=1_000_000)
parser.add_argument("--advice", action="store_true", help="also B_h and the advantage loss (QDP-HRL)")
args = parser.parse_args()
torch.set_num_threads(1)
E, B, obs_dim, act_dim, cap = args.seeds, 256, 17, 6, args.capacity
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
config = make_config({"method": "qdp-hrl" if args.advice else "td3", "seeds": tuple(range(E))})
learner = TD3Learner(config, obs_dim, act_dim, torch.device("cpu"))
buffer = ReplayBuffer(E, cap, obs_dim, act_dim, torch.device("cpu"))
for t in (buffer.obs, buffer.next_obs, buffer.act, buffer.rew, buffer.term):
    t.normal_()
buffer.size = cap
human = None
if args.advice:
    human = AdviceBuffer(E, cap, obs_dim, act_dim, torch.device("cpu"))
    human.obs.normal_()
    human.act.uniform_(-1, 1)
    human.size.fill_(cap)
for _ in range(50):
    batch = buffer.sample(torch.rand(E, B, dtype=torch.float64))
    advised = None
    if human is not None:
        advised = (*human.sample(torch.rand(E, B, dtype=torch.float64)), torch.ones(E, dtype=torch.bool))
    learner.update(batch, torch.randn(E, B, act_dim) * 0.2, advised)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
buffers = buffer.bytes_per_transition() * cap * E
if human is not None:
    buffers += (human.obs[0, 0].numel() + human.act[0, 0].numel()) * 4 * human.slots * E
print(f"seeds {E} advice {args.advice}: peak RSS {peak / 1024:.0f} MiB "
      f"(process before building {before / 1024:.0f} MiB); "
      f"buffers {buffers / 2**20:.0f} MiB = {buffers / 2**20 / E:.0f} MiB per seed; "
      f"peak minus start per seed {(peak - before) / 1024 / E:.0f} MiB")
