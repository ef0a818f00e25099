"""Snakemake script: tables/summary.csv, one row per (task, method)."""

import sys

import pandas as pd

from qdp.analysis import read_runs, summary

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sm = snakemake  # noqa: F821
per_task = len(sm.params.methods) * len(sm.params.seeds)
frames = []
for i, task in enumerate(sm.params.tasks):
    logs = sm.input.logs[i * per_task:(i + 1) * per_task]
    frames.append(summary(read_runs(logs, sm.params.methods, sm.params.seeds), sm.params.window).assign(task=task))
table = pd.concat(frames, ignore_index=True)
table[["task"] + [c for c in table.columns if c != "task"]].to_csv(sm.output[0], index=False)
