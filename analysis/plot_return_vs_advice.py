"""Snakemake script: {task}_return_vs_advice.png."""

import sys

from qdp.study.figures import plot_return_vs_advice
from qdp.study.runs import read_runs

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sm = snakemake  # noqa: F821
table = read_runs(sm.input.logs, sm.params.methods, sm.params.seeds)
plot_return_vs_advice(table, sm.wildcards.task, sm.output[0], window=sm.params.window, plan=sm.params.plan)
