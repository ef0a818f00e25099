"""Snakemake script: {task}_reward.png (vs episode) and {task}_reward_steps.png (vs env steps)."""

import json
import sys

from qdp.study.figures import plot_reward
from qdp.study.runs import read_runs

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sm = snakemake  # noqa: F821
table = read_runs(sm.input.logs, sm.params.methods, sm.params.seeds)
experts = json.load(open(sm.input.experts))
for x, out in (("episode", sm.output.episodes), ("step", sm.output.steps)):
    plot_reward(table, sm.wildcards.task, out, experts, x=x, window=sm.params.window, plan=sm.params.plan)
