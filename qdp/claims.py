"""Per-seed metrics, the human-cost table, and verdicts on the paper's claims (analysis/reference/paper_claims.yaml)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import yaml

from qdp.analysis import last_advice_episode
from qdp.stats import bootstrap_mean_ci, convergence_episode, monitoring_steps

MIN_SEEDS = 3
"""Fewer seeds than this give no verdict: a bootstrap over two values says little."""


def per_seed_metrics(episodes: pd.DataFrame, evals: pd.DataFrame, task: str, success_threshold: float,
                     gate: float, random_return: float, expert_return: float, window: int) -> pd.DataFrame:
    """One row per (method, seed) of one task: convergence, advice, monitoring cost, final score."""
    rows = []
    for (method, seed), run in episodes.groupby(["method", "seed"], sort=False):
        run = run.sort_values("episode")
        final = evals[(evals["method"] == method) & (evals["seed"] == seed)].sort_values("step")
        final_return = float(final["return_raw_mean"].iloc[-1]) if len(final) else float("nan")
        rows.append({
            "task": task, "method": method, "seed": seed, "episodes": len(run), "steps": int(run["step"].iloc[-1]),
            "convergence": convergence_episode(run["return_raw"].to_numpy(), success_threshold, window),
            "last_advice": last_advice_episode(run["episode"], run["advice"]),
            "advice_total": int(run["advice"].sum()), "queries_total": int(run["queries"].sum()),
            "monitoring_steps": monitoring_steps(run, gate),
            "final_return": final_return,
            "final_score": (final_return - random_return) / (expert_return - random_return),
        })
    return pd.DataFrame(rows)


def human_cost(metrics: pd.DataFrame) -> pd.DataFrame:
    """Per task and method: advice, last advised episode, monitoring steps, and return gained per advice vs TD3."""
    grouped = metrics.groupby(["task", "method"], sort=False)
    table = grouped.agg(seeds=("seed", "size"), advice_total=("advice_total", "mean"),
                        last_advice=("last_advice", "mean"), monitoring_steps=("monitoring_steps", "mean"),
                        final_return=("final_return", "mean")).reset_index()
    td3 = table[table["method"] == "td3"].set_index("task")["final_return"]
    gain = table["final_return"] - table["task"].map(td3)
    table["return_gain_vs_td3"] = gain
    table["gain_per_advice"] = np.where(table["advice_total"] > 0, gain / table["advice_total"].where(
        table["advice_total"] > 0), np.nan)
    return table


def load_claims(path) -> list[dict]:
    """The claims file, with each entry checked for the keys its kind needs."""
    claims = yaml.safe_load(open(path))
    needs = {"value": {"paper_value", "tolerance"}, "less": {"versus"}, "close": {"versus", "tolerance"}}
    for claim in claims:
        base = {"id", "task", "source", "kind", "metric", "method", "text"}
        missing = (base | needs.get(claim.get("kind"), set())) - set(claim)
        if claim.get("kind") not in needs or missing:
            raise ValueError(f"claim {claim.get('id', claim)} in {path}: unknown kind or missing {sorted(missing)}")
    return claims


def judge(claim: dict, metrics: pd.DataFrame, reps: int = 2000, seed: int = 0) -> dict:
    """Our value with a 95% interval and the verdict for one claim (rules in paper_claims.yaml)."""
    part = metrics[metrics["task"] == claim["task"]]
    values = part.loc[part["method"] == claim["method"], claim["metric"]].to_numpy(float)
    out = {k: claim.get(k) for k in ("id", "task", "source", "text", "paper_value")}
    out["seeds"] = int(values.size)
    lack = "not enough budget/seeds to say"
    if claim["kind"] == "value":
        mean, low, high = bootstrap_mean_ci(values, reps, seed)
        out |= {"ours": mean, "ci_low": low, "ci_high": high}
        if values.size < MIN_SEEDS or not np.all(np.isfinite(values)):
            out["verdict"] = lack
        else:
            slack = claim["tolerance"] * abs(claim["paper_value"])
            inside = low - slack <= claim["paper_value"] <= high + slack
            out["verdict"] = "reproduced" if inside else "not reproduced"
        return out
    other = part.loc[part["method"] == claim["versus"], claim["metric"]].to_numpy(float)
    n = min(values.size, other.size)
    out["seeds"] = int(n)
    if n < MIN_SEEDS or not (np.all(np.isfinite(values)) and np.all(np.isfinite(other))):
        return out | {"ours": float("nan"), "ci_low": float("nan"), "ci_high": float("nan"), "verdict": lack}
    rng = np.random.default_rng(seed)
    diffs = rng.choice(other, (reps, other.size)).mean(1) - rng.choice(values, (reps, values.size)).mean(1)
    low, high = np.percentile(diffs, [2.5, 97.5])
    diff = float(other.mean() - values.mean())
    out |= {"ours": diff, "ci_low": float(low), "ci_high": float(high)}
    if claim["kind"] == "less":  # versus - method > 0
        out["verdict"] = "reproduced" if low > 0 else ("not reproduced" if high < 0 else lack)
    else:  # close: |difference| <= tolerance
        tol = claim["tolerance"]
        inside, outside = (-tol <= low and high <= tol), (low > tol or high < -tol)
        out["verdict"] = "reproduced" if inside else ("not reproduced" if outside else lack)
    return out


def judge_all(claims: list[dict], metrics: pd.DataFrame, tasks: list[str], reps: int, seed: int) -> pd.DataFrame:
    """Verdicts for the claims whose task and methods were run; the others say so."""
    rows = []
    methods = set(metrics["method"])
    for claim in claims:
        ran = claim["task"] in tasks and claim["method"] in methods and claim.get("versus", claim["method"]) in methods
        if ran:
            rows.append(judge(claim, metrics, reps, seed))
        else:
            rows.append({k: claim.get(k) for k in ("id", "task", "source", "text", "paper_value")}
                        | {"seeds": 0, "verdict": "not run in this profile"})
    return pd.DataFrame(rows)
