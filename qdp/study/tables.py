"""The study's cross-task statistics: score matrices, aggregates, curves, claims and human cost.

Everything here takes loaded tables; the Snakemake scripts in analysis/ only read files and call it.
"""

from __future__ import annotations

import sys

import numpy as np
import pandas as pd

from qdp.study import stats
from qdp.study.claims import EVALS_WORDS, TAIL_WORDS, human_cost, judge_all, paired_values, per_seed_metrics
from qdp.study.cost import render_fps
from qdp.study.verdicts import t_interval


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


def _mean_interval(values, digits: int, signed: bool = False) -> str:
    """'mean [low, high]' of a 95% t interval over seeds (with a sign where `signed`, none on a value that rounds to
    zero: "0.000", not "-0.000"); the mean alone where the interval has no width at the digits shown (one value, no
    spread)."""
    values = pd.Series(values, dtype=float).dropna()
    if values.empty:
        return "—"
    mean, low, high = t_interval(values.to_numpy(), level=0.95)

    def shown(value: float) -> str:
        text = f"{value:z,.{digits}f}"
        return f"+{text}" if signed and not text.startswith("-") and float(text.replace(",", "")) != 0 else text

    return shown(mean) if shown(low) == shown(high) else f"{shown(mean)} [{shown(low)}, {shown(high)}]"


FRONTIER_HEADERS = {"method": "Method", "seeds": "Seeds", "advice": "Advice per seed [95%]",
                    "switches": "Context switches per seed",
                    "flown": f"Advised, {TAIL_WORDS} of training (seeds' range)",
                    "score": "Final score [95%]", "paired": "Final score − TD3's, paired by seed [95%]",
                    "alone": f"The agent alone ({EVALS_WORDS} evaluations) − TD3's, paired by seed [95%]"}
"""The frontier-in-numbers table's columns (`frontier_frame`) and their headers."""


def frontier_frame(per_seed: pd.DataFrame | None, task: str) -> pd.DataFrame:
    """The frontier figure in numbers, one row per method (cells as text): advice spent, context switches, the
    advised share of the steps the training reading averages (the expert's part of it), the final score (training-
    curve reading) with 95% t intervals over seeds, and the difference from TD3's of that score and of the agent
    alone's (its last 3 evaluations), paired by seed (every method runs seed s from TD3's initial weights and reset
    seeds: the seed sets much of a score, so the paired interval is the one that can tell methods apart). Empty
    without the columns or the task."""
    if per_seed is None or not {"advice_total", "final_score_train"} <= set(per_seed):
        return pd.DataFrame(columns=list(FRONTIER_HEADERS))
    part = per_seed[per_seed["task"] == task]
    rows = []
    def gap(method: str, column: str) -> str:
        if method == "td3" or column not in part:
            return "—"
        ours, td3 = paired_values(part, method, "td3", column)
        return _mean_interval(ours - td3, 3, signed=True) if ours.size else "—"

    for method, runs in part.groupby("method", sort=False):
        switches = runs["switches_total"].mean() if "switches_total" in runs else float("nan")
        flown = runs["final_advice_share"].dropna() if "final_advice_share" in runs else pd.Series(dtype=float)
        shares = sorted({f"{v:.0%}" for v in (flown.min(), flown.max())}, key=lambda s: float(s[:-1]))
        rows.append({"method": method, "seeds": len(runs), "advice": _mean_interval(runs["advice_total"], 0),
                     "switches": "—" if pd.isna(switches) else f"{switches:,.0f}",
                     "flown": "–".join(shares) if len(flown) else "—",
                     "score": _mean_interval(runs["final_score_train"], 3), "paired": gap(method, "final_score_train"),
                     "alone": gap(method, "final_score_last3")})
    return pd.DataFrame(rows, columns=list(FRONTIER_HEADERS))
