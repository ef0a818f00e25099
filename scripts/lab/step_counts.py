"""The work of one env step, counted rather than timed: torch ops, `.item()` calls and Python function calls per
step of a method on Pendulum (two seeds, the eager update, small networks: counts do not depend on the sizes),
after learning has started. Counts do not drift with the machine's load, so two checkouts compare beside a study.

Usage (from a checkout's root, its own package importable): python scripts/lab/step_counts.py [--method M]
Compare revisions: `git worktree add --detach /tmp/rev REV`, then run this file from /tmp/rev with PYTHONPATH=. .
"""

import argparse
import collections
import cProfile
import json
import os
import pstats
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, os.getcwd())  # the checkout it runs in, not the one this file lies in

import torch  # noqa: E402

from qdp.config import make_config  # noqa: E402
from qdp.engine.train import Trainer  # noqa: E402
from qdp.tasks import get_card  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--method", default="qdp-hrl")
parser.add_argument("--steps", type=int, default=100, help="steps counted (after 600 of warm-up)")
args = parser.parse_args()

torch.set_num_threads(1)
config = make_config({"task": "pendulum", "method": args.method, "seeds": (0, 1), "total_steps": 100_000,
                      "td3.compile": False, "td3.hidden_dtype": "float32", "td3.hidden": 32, "td3.batch_size": 32,
                      "td3.learning_starts_episodes": 1, "eval_every": 0})
trainer = Trainer(config, get_card("pendulum"), Path(tempfile.mkdtemp()) / "run", checkpoint_every=10**9)
trainer.prepare()
for _ in range(600):  # learning starts after the first episode (200 steps)
    trainer.step_once()
with torch.profiler.profile(activities=[torch.profiler.ProfilerActivity.CPU]) as prof:
    for _ in range(args.steps):
        trainer.step_once()
ops = collections.Counter(e.name for e in prof.events() if e.name.startswith("aten::")
                          and (e.cpu_parent is None or not e.cpu_parent.name.startswith("aten::")))
profile = cProfile.Profile()
profile.enable()
for _ in range(args.steps):
    trainer.step_once()
profile.disable()
trainer.close()
print(json.dumps({"method": args.method, "torch_ops_per_step": sum(ops.values()) / args.steps,
                  "item_calls_per_step": ops["aten::item"] / args.steps,
                  "python_calls_per_step": sum(v[1] for v in pstats.Stats(profile).stats.values()) / args.steps}))
