"""One run's learning curve in blocks of env steps: training episodes, their mean length, the share of the block's
steps the advisor took, the share of episodes above the task's success threshold,
the mean raw training return, the deterministic evaluations' mean return and share above the threshold, and the
block's env steps per second of the run's own clock (`wall_time`: a resumed run's clock goes on from its checkpoint,
a paused one's counts the pause); then
the longest run of consecutive successful training episodes (what a 10-episode moving average above the threshold
needs). For reading what a longer budget can decide from the one curve that went further (e.g. an expert's
pretraining run).

Usage: python scripts/lab/curve_blocks.py SEED_FOLDER [--block 50000]
       (e.g. experts/bipedal_hardcore/run/seed0: docs/lab/journal.md, "Phase three's hardcore plan")
"""

import argparse
import json
from pathlib import Path

import pandas as pd

from qdp import runfiles

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("seed_folder", type=Path, help=f"a seed<k>/ folder with {runfiles.EPISODES} and {runfiles.EVALS} "
                                                    "(a running run's too, in its work folder)")
parser.add_argument("--block", type=int, default=50_000, help="env steps per block")
args = parser.parse_args()

# a finished seed folder holds its record; a running one's (in the work folder .partial-s<k>/) lies one level up
records = [folder / runfiles.RECORD for folder in (args.seed_folder, args.seed_folder.parent)]
if not any(path.is_file() for path in records):
    raise SystemExit(f"{args.seed_folder} has no {runfiles.RECORD} beside it or one level up: not a run's seed folder")
record = json.loads(next(path for path in records if path.is_file()).read_text())
threshold = record["task_card"]["success_threshold"]
episodes = pd.read_csv(args.seed_folder / runfiles.EPISODES)
evals = pd.read_csv(args.seed_folder / runfiles.EVALS)
episodes["block"] = (episodes["step"] - 1) // args.block
evals["block"] = (evals["step"] - 1) // args.block
rows = []
previous_step, previous_wall = 0, 0.0
for block, part in episodes.groupby("block"):
    tested = evals[evals["block"] == block]
    rows.append({"steps": f"{block * args.block // 1000}-{(block + 1) * args.block // 1000}k",
                 "episodes": len(part), "mean length": round(part["length"].mean()),
                 "advised steps": f"{part['advice'].sum() / part['length'].sum():.1%}",
                 "above (training)": f"{(part['return_raw'] > threshold).mean():.1%}",
                 "mean training return": round(part["return_raw"].mean(), 1),
                 "evaluation mean": round(tested["return_raw_mean"].mean(), 1),
                 "evaluation above": f"{tested['success_rate'].mean():.0%}",
                 "env steps/s": round((part["step"].iloc[-1] - previous_step)
                                      / (part["wall_time"].iloc[-1] - previous_wall), 1)})
    previous_step, previous_wall = part["step"].iloc[-1], part["wall_time"].iloc[-1]
print(f"success threshold {threshold}")
print(pd.DataFrame(rows).to_string(index=False))
streak = longest = 0
for success in episodes["return_raw"] > threshold:
    streak = streak + 1 if success else 0
    longest = max(longest, streak)
print(f"longest run of training episodes above {threshold}: {longest}; best training return "
      f"{episodes['return_raw'].max():.1f}")
