"""Snakemake script: cross-task statistics, claims and human cost (logic in qdp.study.tables)."""

import json
import sys

import pandas as pd

from qdp.study.claims import READINGS, load_claims
from qdp.study.figures import plot_final_scores, plot_frontier, plot_performance_profile, plot_sample_efficiency
from qdp.study.runs import read_runs, split_by_task
from qdp.study.tables import compute
from qdp.tasks import get_card

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sm = snakemake  # noqa: F821
tasks, methods, seeds = sm.params.tasks, sm.params.methods, sm.params.seeds


def load(paths, kind):
    return pd.concat([read_runs(logs, methods, seeds[t], kind).assign(task=t)
                      for t, logs in split_by_task(paths, tasks, methods, seeds)], ignore_index=True)


result = compute(
    load(sm.input.episodes, "episodes"), load(sm.input.evals, "evals"),
    cards={t: get_card(t) for t in tasks},
    experts={t: json.load(open(p)) for t, p in zip(tasks, sm.input.experts)},
    randoms={t: json.load(open(p)) for t, p in zip(tasks, sm.input.randoms)},
    totals=dict(sm.params.totals), methods=methods, claims=load_claims(sm.input.claims),
    window=sm.params.window, reps=sm.params.reps, seed=sm.params.random_state,
)
for name in ("per_seed", "aggregates", "improvement", "human_cost", "claims", "efficiency"):
    result[name].to_csv(sm.output[name], index=False)
taus, profile = result["profile"]
plot_performance_profile(profile, taus, sm.output.profile, plan=sm.params.plan)
plot_sample_efficiency(result["efficiency"], sm.output.efficiency_plot, plan=sm.params.plan)
readings = [(name, column) for name, column, _ in READINGS["final_score"]]
for task, scores, frontier in zip(tasks, sm.output.final_scores, sm.output.frontiers):
    per_seed = result["per_seed"][result["per_seed"]["task"] == task]
    plot_final_scores(per_seed, task, scores, readings, sm.params.plan)
    plot_frontier(per_seed, task, frontier, dict(sm.params.gates), sm.params.plan)
