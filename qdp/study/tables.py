"""The study's cross-task statistics: score matrices, aggregates, curves, claims and human cost.

Everything here takes loaded tables; the Snakemake scripts in analysis/ only read files and call it.
"""

from __future__ import annotations

import sys

import numpy as np
import pandas as pd

from qdp.study import stats
from qdp.study.claims import human_cost, judge_all, per_seed_metrics
from qdp.study.cost import render_fps


def score_matrices(metrics: pd.DataFrame, tasks: list[str], methods: list[str]) -> dict[str, np.ndarray]:
    """method -> (seeds, tasks) matrix of final expert-normalised scores, over the seeds that ran on every task
    (rliable needs as many runs on each task; a study with per-task seeds aggregates its common seeds)."""
    out = {}
    for method in methods:
        part = metrics[metrics["method"] == method]
        table = part.pivot_table(index="seed", columns="task", values="final_score").reindex(columns=tasks)
        out[method] = table.dropna().to_numpy()
    return out


def sample_efficiency(evals: pd.DataFrame, totals: dict[str, int], baselines: dict[str, tuple[float, float]],
                      methods: list[str], reps: int, seed: int, points: int = 10) -> pd.DataFrame:
    """IQM of normalised eval scores at fractions of each task's budget (tasks differ in budget).

    evals: rows of evals.csv with task, method, seed; totals: task -> steps per seed;
    baselines: task -> (random return, expert return). Returns method, fraction, step_fraction, IQM, CI.
    """
    tasks = list(totals)
    rows = []
    if not tasks:
        return pd.DataFrame(rows, columns=["method", "step", "value", "ci_low", "ci_high"])
    for fraction in np.linspace(1.0 / points, 1.0, points):
        scores = {}
        for method in methods:
            cols = []
            for task in tasks:
                part = evals[(evals["task"] == task) & (evals["method"] == method)]
                part = part[part["step"] <= fraction * totals[task] + 1e-9]
                last = part.sort_values("step").groupby("seed")["return_raw_mean"].last()
                cols.append(pd.Series(stats.normalise(last, *baselines[task]), index=last.index))
            matrix = pd.concat(cols, axis=1).dropna()  # the seeds that ran (and were evaluated) on every task
            if matrix.empty:
                break
            scores[method] = matrix.to_numpy()
        if len(scores) != len(methods):
            continue
        iqm = stats.interval_estimates(scores, reps, seed, metrics=("IQM",)).set_index("method")
        for method in methods:
            rows.append({"method": method, "step": fraction, "value": float(iqm.loc[method, "value"]),
                         "ci_low": float(iqm.loc[method, "ci_low"]), "ci_high": float(iqm.loc[method, "ci_high"])})
    return pd.DataFrame(rows, columns=["method", "step", "value", "ci_low", "ci_high"])


def normalised_tasks(baselines: dict[str, tuple[float, float]]) -> list[str]:
    """The tasks whose expert beats the random policy (baselines: task -> (random, expert) return); the others have
    no expert-normalised score and are left out of the cross-task statistics, each named on stderr."""
    scored = []
    for task, (random_return, expert_return) in baselines.items():
        if stats.normalisable(random_return, expert_return):
            scored.append(task)
        else:
            print(f"{task}: the expert's evaluation return ({expert_return:.1f}) does not beat the random policy's "
                  f"({random_return:.1f}); no expert-normalised score: left out of the cross-task statistics",
                  file=sys.stderr)
    return scored


def compute(episodes: pd.DataFrame, evals: pd.DataFrame, cards: dict, experts: dict, randoms: dict,
            totals: dict, methods: list[str], claims: list[dict], window: int, reps: int, seed: int) -> dict:
    """All cross-task tables. episodes/evals carry task, method, seed columns.

    cards: task -> TaskCard; experts: task -> expert.json record; randoms: task -> random-policy record.
    """
    tasks = list(cards)
    baselines = {t: (randoms[t]["mean"], experts[t]["expert"]["eval_mean"]) for t in tasks}
    scored = normalised_tasks(baselines)
    per_seed = pd.concat([
        per_seed_metrics(episodes[episodes["task"] == t], evals[evals["task"] == t], t, cards[t].success_threshold,
                         cards[t].return_gate, *baselines[t], window)
        for t in tasks], ignore_index=True)
    scores = score_matrices(per_seed, scored, methods)
    if not all(len(matrix) for matrix in scores.values()):
        scores = {}  # no task normalised, or no seed that ran on every such task
    taus = np.linspace(-0.5, 1.5, 81)
    target = "qdp-hrl" if "qdp-hrl" in methods else methods[0]
    aggregates = (stats.interval_estimates(scores, reps, seed) if scores else
                  pd.DataFrame(columns=["method", "metric", "value", "ci_low", "ci_high"]))
    return {
        "per_seed": per_seed,
        "aggregates": aggregates.assign(tasks=" ".join(scored)),
        "improvement": stats.probability_of_improvement(scores, target, reps, seed),
        "profile": (taus, stats.performance_profile(scores, taus)),
        "efficiency": sample_efficiency(evals, {t: totals[t] for t in scored}, baselines, methods, reps, seed),
        "human_cost": human_cost(per_seed, {t: render_fps(cards[t]) for t in tasks}),
        "claims": judge_all(claims, per_seed, tasks, reps, seed, {t: cards[t].paper_episodes for t in tasks},
                            {t: cards[t].budgets.get("paper") for t in tasks}),
    }
