"""Snakemake script: {task}_success.png, success rate per seed as box plots."""

import sys

from qdp.study.figures import plot_success
from qdp.study.runs import read_runs

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sm = snakemake  # noqa: F821
plot_success(read_runs(sm.input.logs, sm.params.methods, sm.params.seeds), sm.wildcards.task, sm.output[0],
             plan=sm.params.plan)
