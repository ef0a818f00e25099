"""Snakemake script: tables/summary.csv, one row per (task, method)."""

import sys

import pandas as pd

from qdp.study.runs import read_runs, split_by_task, summary

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sm = snakemake  # noqa: F821
frames = []
for task, logs in split_by_task(sm.input.logs, sm.params.tasks, sm.params.methods, sm.params.seeds):
    table = read_runs(logs, sm.params.methods, sm.params.seeds[task])
    frames.append(summary(table, sm.params.window).assign(task=task))
table = pd.concat(frames, ignore_index=True)
table[["task"] + [c for c in table.columns if c != "task"]].to_csv(sm.output[0], index=False)
