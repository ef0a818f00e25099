"""Snakemake script: {task}_suggestions.png, cumulative advice vs episode."""

import sys

from qdp.study.figures import plot_suggestions
from qdp.study.runs import read_runs

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sm = snakemake  # noqa: F821
plot_suggestions(read_runs(sm.input.logs, sm.params.methods, sm.params.seeds), sm.wildcards.task, sm.output[0],
                 plan=sm.params.plan)
