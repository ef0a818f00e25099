"""Per-seed metrics, the human-cost table, and verdicts on the paper's claims (analysis/reference/paper_claims.yaml)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import yaml

from qdp.study.analysis import last_advice_episode
from qdp.study.stats import bootstrap_mean_ci, convergence_episode, monitoring_steps, normalisable, normalise

MIN_SEEDS = 3
"""Fewer seeds than this give no verdict: a bootstrap over two values says little."""
CENSORED = ("convergence", "last_advice")
"""Metrics that a run's budget can cut short: a seed without a value (never converged, or still advised)
is right-censored at its number of episodes, i.e. its value is known to lie beyond that."""
LACK = "not enough budget/seeds to say"
FLOOR = {"success_rate": 0.0}
"""A metric's floor: where every seed of both methods sits at it (no training episode passed the success
threshold), the budget ended before the metric could tell them apart; such a comparison gets no verdict."""
POWER = (1.96 + 0.84) / 1.96
"""A 95% interval's half-width h is 1.96 standard errors; with 80% power it excludes a bound at distance d once
(1.96 + 0.84) standard errors fit into d, i.e. once h shrinks to d / POWER."""


def per_seed_metrics(episodes: pd.DataFrame, evals: pd.DataFrame, task: str, success_threshold: float,
                     gate: float, random_return: float, expert_return: float, window: int) -> pd.DataFrame:
    """One row per (method, seed) of one task: convergence, advice, monitoring cost, final score (NaN where the
    task's expert does not beat the random policy: no normalised score is defined there)."""
    rows, scored = [], normalisable(random_return, expert_return)
    for (method, seed), run in episodes.groupby(["method", "seed"], sort=False):
        run = run.sort_values("episode")
        final = evals[(evals["method"] == method) & (evals["seed"] == seed)].sort_values("step")
        final_return = float(final["return_raw_mean"].iloc[-1]) if len(final) else float("nan")
        rows.append({
            "task": task, "method": method, "seed": seed, "episodes": len(run), "steps": int(run["step"].iloc[-1]),
            "convergence": convergence_episode(run["return_raw"].to_numpy(), success_threshold, window),
            "last_advice": last_advice_episode(run["episode"], run["advice"]),
            "advice_total": int(run["advice"].sum()), "queries_total": int(run["queries"].sum()),
            "success_rate": float((run["return_raw"] > success_threshold).mean()),
            "monitoring_steps": monitoring_steps(run, gate),
            "final_return": final_return,
            "final_score": float(normalise(final_return, random_return, expert_return)) if scored else float("nan"),
        })
    return pd.DataFrame(rows)


def human_cost(metrics: pd.DataFrame, fps: dict[str, float] | None = None) -> pd.DataFrame:
    """Per task and method: prompts, advice, last advised episode, monitoring steps (and, given each task's render
    rate `fps`, the minutes a person watching in real time would spend on them), and return gained per advice vs
    TD3."""
    grouped = metrics.groupby(["task", "method"], sort=False)
    table = grouped.agg(seeds=("seed", "size"), prompts=("queries_total", "mean"),
                        advice_total=("advice_total", "mean"), last_advice=("last_advice", "mean"),
                        monitoring_steps=("monitoring_steps", "mean"), final_return=("final_return", "mean"))
    table = table.reset_index()
    if fps is not None:
        table.insert(table.columns.get_loc("monitoring_steps") + 1, "watch_min_at_render_rate",
                     table["monitoring_steps"] / table["task"].map(fps) / 60.0)
    td3 = table[table["method"] == "td3"].set_index("task")["final_return"]
    gain = table["final_return"] - table["task"].map(td3)
    table["return_gain_vs_td3"] = gain
    table["gain_per_advice"] = gain / table["advice_total"].where(table["advice_total"] > 0)  # NaN without advice
    return table


def load_claims(path) -> list[dict]:
    """The claims file, with each entry checked for the keys its kind needs."""
    claims = yaml.safe_load(open(path))
    needs = {"value": {"paper_value", "tolerance"}, "less": {"versus"}, "more": {"versus"},
             "close": {"versus", "tolerance"}}
    for claim in claims:
        base = {"id", "task", "source", "kind", "metric", "method", "text"}
        missing = (base | needs.get(claim.get("kind"), set())) - set(claim)
        if claim.get("kind") not in needs or missing:
            raise ValueError(f"claim {claim.get('id', claim)} in {path}: unknown kind or missing {sorted(missing)}")
        if claim["kind"] in ("more", "close") and claim["metric"] in CENSORED:  # a bound decides only "later"
            raise ValueError(f"claim {claim['id']} in {path}: kind '{claim['kind']}' takes no censored metric "
                             f"(use 'less', or 'value' against the paper's number)")
    return claims


def _values(part: pd.DataFrame, method: str, metric: str) -> tuple[np.ndarray, np.ndarray]:
    """A method's per-seed values and, for a censored metric, the bound each value is known to exceed
    (the value itself where it was observed, the seed's episode count where it was not)."""
    rows = part[part["method"] == method]
    values = rows[metric].to_numpy(float)
    if metric not in CENSORED:
        return values, values
    return values, np.where(np.isfinite(values), values, rows["episodes"].to_numpy(float))


def _difference_ci(a: np.ndarray, b: np.ndarray, reps: int, seed: int) -> tuple[float, float, float]:
    """mean(a) - mean(b) with a percentile-bootstrap 95% interval (seeds resampled within each side)."""
    rng = np.random.default_rng(seed)
    diffs = rng.choice(a, (reps, a.size)).mean(1) - rng.choice(b, (reps, b.size)).mean(1)
    low, high = np.percentile(diffs, [2.5, 97.5])
    return float(a.mean() - b.mean()), float(low), float(high)


def judge(claim: dict, metrics: pd.DataFrame, reps: int = 2000, seed: int = 0) -> dict:
    """Our value with a 95% interval and the verdict for one claim (rules in paper_claims.yaml).

    Censored seeds (CENSORED) enter at their bound, and only where that is conservative: a bound can show
    that a value is later than the paper's, or that B (censored) is later than A (observed), never the
    reverse. `censored` counts the seeds that entered at a bound; `ours` is then a lower bound.
    """
    part = metrics[metrics["task"] == claim["task"]]
    values, bounds = _values(part, claim["method"], claim["metric"])
    out = {k: claim.get(k) for k in ("id", "task", "source", "kind", "metric", "text", "paper_value")}
    out["seeds"] = int(values.size)
    nan = {"ours": float("nan"), "ci_low": float("nan"), "ci_high": float("nan"), "censored": 0}
    if claim["kind"] == "value":
        censored = int((~np.isfinite(values)).sum())
        mean, low, high = bootstrap_mean_ci(bounds, reps, seed)
        out |= {"ours": mean, "ci_low": low, "ci_high": high, "censored": censored}
        slack = claim["tolerance"] * abs(claim["paper_value"])
        if values.size < MIN_SEEDS or not np.all(np.isfinite(bounds)):
            out["verdict"] = LACK
        elif censored:  # the true mean lies above `mean`: only "later than the paper" can be shown
            out["verdict"] = "not reproduced" if low - slack > claim["paper_value"] else LACK
        else:
            inside = low - slack <= claim["paper_value"] <= high + slack
            out["verdict"] = "reproduced" if inside else "not reproduced"
        return out
    other, other_bounds = _values(part, claim["versus"], claim["metric"])
    n = min(values.size, other.size)
    out["seeds"] = int(n)
    if n < MIN_SEEDS or not (np.all(np.isfinite(bounds)) and np.all(np.isfinite(other_bounds))):
        return out | nan | {"verdict": LACK}
    floor = FLOOR.get(claim["metric"])
    if floor is not None and np.all(values == floor) and np.all(other == floor):
        return out | {"ours": 0.0, "ci_low": 0.0, "ci_high": 0.0, "censored": 0, "verdict": LACK}
    if claim["kind"] == "less":  # method < factor x versus, judged on factor x versus - method
        factor = float(claim.get("factor", 1.0))
        other, other_bounds = factor * other, factor * other_bounds
        mine_seen, other_seen = np.isfinite(values).all(), np.isfinite(other).all()
        if not (mine_seen or other_seen):
            return out | nan | {"censored": int((~np.isfinite(values)).sum() + (~np.isfinite(other)).sum()),
                                "verdict": LACK}
        if mine_seen:  # versus at its bounds: a lower bound of the difference, so only "> 0" is decided by it
            diff, low, high = _difference_ci(other_bounds, values, reps, seed)
            censored = int((~np.isfinite(other)).sum())
            verdict = "reproduced" if low > 0 else ("not reproduced" if high < 0 and not censored else LACK)
        else:  # method at its bounds, versus observed: an upper bound of the difference decides only "< 0"
            diff, low, high = _difference_ci(other, bounds, reps, seed)
            censored = int((~np.isfinite(values)).sum())
            verdict = "not reproduced" if high < 0 else LACK
        return out | {"ours": diff, "ci_low": low, "ci_high": high, "censored": censored, "verdict": verdict}
    if claim["kind"] == "more":  # method > versus, judged on method - versus
        diff, low, high = _difference_ci(values, other, reps, seed)
        verdict = "reproduced" if low > 0 else ("not reproduced" if high < 0 else LACK)
        return out | {"ours": diff, "ci_low": low, "ci_high": high, "censored": 0, "verdict": verdict}
    # close: |method - versus| <= tolerance (x versus's mean with `relative`), judged on versus - method
    diff, low, high = _difference_ci(other, values, reps, seed)
    tol = claim["tolerance"] * (abs(other.mean()) if claim.get("relative") else 1.0)
    inside, outside = (-tol <= low and high <= tol), (low > tol or high < -tol)
    verdict = "reproduced" if inside else ("not reproduced" if outside else LACK)
    return out | {"ours": diff, "ci_low": low, "ci_high": high, "censored": 0, "verdict": verdict}


def waits_on_budget(kind: str, row) -> bool:
    """Whether more seeds cannot decide an undecided claim, a longer budget can: a `value` claim, censored seeds,
    or an interval of zero width (every resample alike, e.g. both methods at a FLOOR)."""
    low = row.get("ci_low")
    flat = low is not None and not pd.isna(low) and low == row.get("ci_high")
    return kind == "value" or bool(row.get("censored", 0)) or flat


def seeds_to_decide(claim: dict, row: dict, metrics: pd.DataFrame) -> float:
    """Seeds per method at which an undecided claim would get a verdict, if the measured difference and spread
    held: the interval's half-width shrinks as 1/sqrt(seeds), and with 80% power it clears the bound that decides
    the claim (0 for `less`/`more`, the tolerance for `close`) once it is the distance to that bound / POWER.
    NaN where the verdict is in, where a longer budget decides instead (`waits_on_budget`), or without an
    interval; inf for a difference exactly at its bound."""
    if row["verdict"] != LACK or waits_on_budget(claim["kind"], row) or not np.isfinite(row["ci_low"]):
        return float("nan")
    distance = abs(row["ours"])
    if claim["kind"] == "close":
        tol = claim["tolerance"]
        if claim.get("relative"):
            part = metrics[metrics["task"] == claim["task"]]
            tol *= abs(_values(part, claim["versus"], claim["metric"])[0].mean())
        distance = abs(distance - tol)
    half = (row["ci_high"] - row["ci_low"]) / 2
    if distance == 0:
        return float("inf")
    return float(np.ceil(row["seeds"] * (POWER * half / distance) ** 2))


def judge_all(claims: list[dict], metrics: pd.DataFrame, tasks: list[str], reps: int, seed: int) -> pd.DataFrame:
    """Verdicts for the claims whose task and methods were run, with the seeds that would decide an undecided one
    (`seeds_to_decide`); the others say they were not run."""
    rows = []
    methods = set(metrics["method"])
    for claim in claims:
        ran = claim["task"] in tasks and claim["method"] in methods and claim.get("versus", claim["method"]) in methods
        if ran:
            row = judge(claim, metrics, reps, seed)
            rows.append(row | {"seeds_to_decide": seeds_to_decide(claim, row, metrics)})
        else:
            rows.append({k: claim.get(k) for k in ("id", "task", "source", "kind", "metric", "text", "paper_value")}
                        | {"seeds": 0, "censored": 0, "verdict": "not run in this profile"})
    return pd.DataFrame(rows)
