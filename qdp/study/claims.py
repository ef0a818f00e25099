"""Per-seed metrics, the human-cost table, and verdicts on the paper's claims (analysis/reference/paper_claims.yaml)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import yaml

from qdp.study import verdicts
from qdp.study.runs import last_advice_episode
from qdp.study.stats import convergence_episode, first_crossing, monitoring_steps, normalisable, normalise

MIN_SEEDS = 3
"""Fewer seeds per method than this give no verdict: an exact permutation test of 3 against 3 seeds has 20
relabellings, so its smallest one-sided p-value is 1/20 = 0.05 (the level); 2 against 2 cannot go below 1/6."""
CENSORED = {"convergence": "episodes", "convergence_first": "episodes", "convergence_first_steps": "steps",
            "convergence_eval": "episodes", "last_advice": "episodes"}
"""Metrics that a run's budget can cut short, with their bound: a seed without a value (never converged, or still
advised) is right-censored at its number of episodes (env steps for a value in steps), i.e. lies beyond that."""
PAIRED_MIN_SEEDS = 5
"""The fewest seeds in common at which a `paired` claim's sign-flip test can reach the level: its smallest one-sided
p-value is 1/2^n (5 seeds: 1/32 = 0.031; 4 seeds: 1/16 = 0.0625)."""
PAIRED_READING = ", paired by seed"
"""The reading's suffix of a `paired: true` claim in claims.csv (whose `paired` column says so too)."""
LACK = "not enough budget/seeds to say"
FLOOR = {"success_rate": 0.0}
"""A metric's floor: where every seed of both methods sits at it (no training episode passed the success
threshold), the budget ended before the metric could tell them apart; such a comparison gets no verdict."""
POWER = (1.96 + 0.84) / 1.96
"""A 95% interval's half-width h is 1.96 standard errors; with 80% power it excludes a bound at distance d once
(1.96 + 0.84) standard errors fit into d, i.e. once h shrinks to d / POWER."""
SEED_CAP = 1000
"""More seeds than this per method to decide a claim: there is no difference worth finding ("> 1000 seeds")."""
TRAIN_TAIL = 0.1
"""The training-curve reading of a final score: the mean raw return of the last 10% of training episodes."""
LAST_EVALS = 3
"""The smoothed evaluation reading of a final score: the mean of the last 3 deterministic evaluations."""
TAIL_WORDS, EVALS_WORDS = f"last {TRAIN_TAIL:.0%}", f"last {LAST_EVALS}"
"""The two readings as the prose, the figures and the table headers say them ("last 10%", "last 3")."""
READINGS = {
    "final_score": ((f"{TAIL_WORDS} of training episodes", "final_score_train", "mean"),
                    ("last evaluation", "final_score", "mean"),
                    (f"mean of the last {LAST_EVALS} evaluations", "final_score_last3", "mean")),
    "convergence": (("first crossing", "convergence_first", "mean"),
                    ("stays above to the end", "convergence", "mean"),
                    ("first crossing, in env steps", "convergence_first_steps", "mean"),
                    ("first evaluation above it (the agent alone)", "convergence_eval", "mean")),
    "success_rate": (("median over seeds", "success_rate", "median"),
                     ("mean over seeds", "success_rate", "mean")),
}
"""Every reasonable reading of a metric: (name, per-seed column, statistic over seeds); the first is the primary
one (PRIMARY_WHY says why). A metric not listed has one reading: its own column, the mean. The env-steps reading
of convergence asks whether "faster" holds per sample as well as per episode (a method whose episodes are shorter
could cross in fewer episodes but not in fewer steps); `value` claims, whose paper value is in episodes, skip it.
The evaluation reading asks whether the agent alone (deterministic, no advice, no exploration noise) got there
first, since an advised method's training returns include the steps its expert flew: the episodes trained when
the first periodic evaluation's mean return passed the threshold."""
IN_STEPS = ("convergence_first_steps",)
EVALUATED = ("final_score", "final_score_last3", "convergence_eval")
"""Per-seed columns read off the periodic evaluations: runs without them (eval_every = 0) have no such reading."""
EARLY_SHARE = 0.25
"""A task's runs of at most this share of the paper's length (its card's `budgets.paper`, in env steps) are an early
phase: claims about the end of training (END_OF_TRAINING) are measured there, never given a verdict."""
END_OF_TRAINING = ("final_score", "convergence")
"""The metrics whose claims speak of the end of the paper's training (the final score, when a method converges;
a `close` claim on a final score too): at an early-phase budget they read 'early phase'."""
EARLY = "early phase"
"""The verdict of a claim about the end of training at an early-phase budget: what was measured, not judged."""
NOMINAL_ONLY = "nominal only"
"""The headline of a claim decided by its own 5% test whose false-discovery q within the study's family is above
0.05: its per-test verdict stands in the table, labelled nominal; the headline does not count it."""
PRIMARY_WHY = {
    "final_score": "the paper's reward figures plot the training return, not a separate evaluation",
    "convergence": "a reward figure shows where its moving average reaches the threshold; a later dip is not read",
    "success_rate": "the paper's success figures are box plots, whose line is the median",
}


def training_tail(run: pd.DataFrame) -> pd.DataFrame:
    """The episodes (rows, in episode order) that the training reading of a final score averages: the last
    TRAIN_TAIL of them, at least one."""
    return run.iloc[-max(1, int(np.ceil(TRAIN_TAIL * len(run)))):]


def per_seed_metrics(episodes: pd.DataFrame, evals: pd.DataFrame, task: str, success_threshold: float,
                     gate: float, random_return: float, expert_return: float, window: int) -> pd.DataFrame:
    """One row per (method, seed) of one task: convergence, advice, monitoring cost, final score (NaN where the
    task's expert does not beat the random policy: no normalised score is defined there) and the advised share of
    the steps its training reading averages (`final_advice_share`: how much of that reading the expert flew, where
    the return gate was still open at the end)."""
    rows, scored = [], normalisable(random_return, expert_return)
    for (method, seed), run in episodes.groupby(["method", "seed"], sort=False):
        run = run.sort_values("episode")
        final = evals[(evals["method"] == method) & (evals["seed"] == seed)].sort_values("step")
        final_return = float(final["return_raw_mean"].iloc[-1]) if len(final) else float("nan")
        last3 = float(final["return_raw_mean"].iloc[-LAST_EVALS:].mean()) if len(final) else float("nan")
        last = training_tail(run)
        tail = last["return_raw"]
        score = (lambda r: float(normalise(r, random_return, expert_return))) if scored else (lambda r: float("nan"))
        first = first_crossing(run["return_raw"].to_numpy(), success_threshold, window)
        passed = final.loc[final["return_raw_mean"] > success_threshold, "step"]
        rows.append({
            "task": task, "method": method, "seed": seed, "episodes": len(run), "steps": int(run["step"].iloc[-1]),
            "convergence": convergence_episode(run["return_raw"].to_numpy(), success_threshold, window),
            "convergence_first": first,
            "convergence_first_steps": float(run["step"].iloc[int(first) - 1]) if np.isfinite(first) else np.nan,
            "convergence_eval": float((run["step"] <= passed.iloc[0]).sum()) if len(passed) else np.nan,
            "evaluations": len(final),
            "last_advice": last_advice_episode(run["episode"], run["advice"]),
            "advice_total": int(run["advice"].sum()), "queries_total": int(run["queries"].sum()),
            "switches_total": float(run["switches"].sum(min_count=1)) if "switches" in run else float("nan"),
            "success_rate": float((run["return_raw"] > success_threshold).mean()),
            "monitoring_steps": monitoring_steps(run, gate),
            "final_return": final_return,
            "final_score": score(final_return),
            "final_score_last3": score(last3),
            "final_return_train": float(tail.mean()),
            "final_score_train": score(float(tail.mean())),
            "final_advice_share": (float(last["advice"].sum() / last["length"].sum())
                                   if "length" in last and last["length"].sum() > 0 else float("nan")),
        })
    return pd.DataFrame(rows)


def human_cost(metrics: pd.DataFrame, fps: dict[str, float] | None = None) -> pd.DataFrame:
    """Per task and method: prompts, advice, last advised episode (unknown while a seed was still advised at its end;
    still_advised_seeds counts them), monitoring steps (and, given each task's render
    rate `fps`, the minutes a person watching in real time would spend on them), and return gained per advice vs
    TD3."""
    grouped = metrics.groupby(["task", "method"], sort=False)
    if "switches_total" not in metrics:
        metrics = metrics.assign(switches_total=float("nan"))
        grouped = metrics.groupby(["task", "method"], sort=False)
    table = grouped.agg(seeds=("seed", "size"), prompts=("queries_total", "mean"),
                        switches=("switches_total", "mean"),
                        advice_total=("advice_total", "mean"),
                        # a seed still advised at its end (NaN) leaves the method's last advised episode unknown
                        last_advice=("last_advice", lambda c: c.mean(skipna=False)),
                        still_advised_seeds=("last_advice", lambda c: int(c.isna().sum())),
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


CLAIM_KEYS = {"id", "task", "source", "kind", "metric", "method", "text", "versus", "paper_value", "tolerance",
              "relative", "factor", "paired", "check"}
"""Every key a claim may have (paper_claims.yaml's header says what each means); any other is a typo."""


def load_claims(path) -> list[dict]:
    """The claims file, with each entry checked for the keys its kind needs and for keys no claim has."""
    claims = yaml.safe_load(open(path))
    needs = {"value": {"paper_value", "tolerance"}, "less": {"versus"}, "more": {"versus"},
             "close": {"versus", "tolerance"}}
    for claim in claims:
        base = {"id", "task", "source", "kind", "metric", "method", "text"}
        missing = (base | needs.get(claim.get("kind"), set())) - set(claim)
        if claim.get("kind") not in needs or missing:
            raise ValueError(f"claim {claim.get('id', claim)} in {path}: unknown kind or missing {sorted(missing)}")
        unknown = set(claim) - CLAIM_KEYS
        if unknown:
            raise ValueError(f"claim {claim['id']} in {path}: unknown key(s) {sorted(unknown)}; a claim's keys are "
                             f"{sorted(CLAIM_KEYS)}")
        if claim["kind"] in ("more", "close") and claim["metric"] in CENSORED:  # a bound decides only "later"
            raise ValueError(f"claim {claim['id']} in {path}: kind '{claim['kind']}' takes no censored metric "
                             f"(use 'less', or 'value' against the paper's number)")
        if "check" in claim and claim["check"] not in (True, False):
            raise ValueError(f"claim {claim['id']} in {path}: 'check' is true or false (a check of the study's design, "
                             f"reported apart from its findings; got {claim['check']!r})")
        if "paired" in claim and (claim["paired"] not in (True, False) or claim["kind"] not in ("less", "more")):
            raise ValueError(f"claim {claim['id']} in {path}: 'paired' is true or false, and only for a 'less' or "
                             f"'more' claim (got {claim['paired']!r} on a '{claim['kind']}' claim)")
    return claims


def _values(part: pd.DataFrame, method: str, column: str) -> tuple[np.ndarray, np.ndarray]:
    """A method's per-seed values and, for a censored column, the bound each value is known to exceed
    (the value itself where it was observed, the seed's episode count where it was not)."""
    rows = part[part["method"] == method]
    values = rows[column].to_numpy(float)
    if column not in CENSORED:
        return values, values
    return values, np.where(np.isfinite(values), values, rows[CENSORED[column]].to_numpy(float))


def _budgets(part: pd.DataFrame, method: str, column: str) -> np.ndarray:
    """Each seed's budget in a censored column's unit (episodes, or env steps): how far its value could be seen."""
    return part.loc[part["method"] == method, CENSORED[column]].to_numpy(float)


def common_horizon(values: np.ndarray, seen: np.ndarray, budgets: np.ndarray, other: np.ndarray,
                   other_seen: np.ndarray, other_budgets: np.ndarray):
    """Both sides censored at one horizon, the shortest budget of any seed of either: a value seen beyond it becomes
    'beyond the horizon', a censored one is bounded by it. Gehan's test is exact only where every seed was watched
    equally long; with unequal budgets (a method whose episodes are longer runs fewer of them) the side watched
    longer would see late values the other cannot. Returns (values, seen, other, other_seen)."""
    horizon = float(min(budgets.min(), other_budgets.min()))

    def cut(v, s):
        late = ~s | (v > horizon)
        return np.where(late, horizon, v), ~late

    return (*cut(values, seen), *cut(other, other_seen))


def paired_values(part: pd.DataFrame, method: str, versus: str, column: str) -> tuple[np.ndarray, np.ndarray]:
    """The two methods' values on the seeds both have, in seed order (a `paired` claim's pairs)."""
    a, b = (part[part["method"] == m].set_index("seed")[column] for m in (method, versus))
    common = a.index.intersection(b.index).sort_values()
    return a.loc[common].to_numpy(float), b.loc[common].to_numpy(float)


def readings(claim: dict) -> tuple[tuple[str, str, str], ...]:
    """The readings a claim is judged under, (name, per-seed column, statistic), the primary one first. `close`
    and `value` claims are judged by t-based equivalence tests, and `paired` ones by a test of the mean per-seed
    difference, which compare means: their median readings are left out."""
    single = {"advice_total": "advice over the run, mean over seeds", "last_advice": "last advised episode, mean"}
    listed = READINGS.get(claim["metric"], ((single.get(claim["metric"], claim["metric"]), claim["metric"], "mean"),))
    if claim["kind"] in ("close", "value") or claim.get("paired"):
        listed = tuple(r for r in listed if r[2] == "mean")
    if claim["kind"] == "value":
        listed = tuple(r for r in listed if r[1] not in IN_STEPS)
    return listed


def _difference_ci(a: np.ndarray, b: np.ndarray, statistic: str, reps: int, seed: int) -> tuple[float, float, float]:
    """stat(a) - stat(b) with a 95% interval for the table: Welch-t for means, a percentile bootstrap (seeds
    resampled within each side) for medians. The verdict comes from the permutation test, not from this."""
    if statistic == "mean":
        return verdicts.welch_interval(a, b, level=0.95)
    rng = np.random.default_rng(seed)
    diffs = np.median(rng.choice(a, (reps, a.size)), 1) - np.median(rng.choice(b, (reps, b.size)), 1)
    low, high = np.percentile(diffs, [2.5, 97.5])
    return float(np.median(a) - np.median(b)), float(low), float(high)


def _seeds_needed(seeds: int, half: float, distance: float) -> float:
    """Seeds per method at which an interval of half-width `half` (at `seeds`) shrinks, as 1/sqrt(seeds), until
    it clears a bound at `distance` with 80% power; inf for a difference exactly at its bound."""
    if not (np.isfinite(half) and np.isfinite(distance)):
        return float("nan")
    if distance <= 0:
        return float("inf")
    return float(max(seeds, np.ceil(seeds * (POWER * half / distance) ** 2)))


def judge_reading(claim: dict, part: pd.DataFrame, column: str, statistic: str, reps: int = 2000,
                  seed: int = 0) -> dict:
    """One reading's verdict (rules in paper_claims.yaml's header): verdict, ours, ci_low, ci_high, level (of the
    interval), p_value (of the permutation test, for less/more), censored, leans (the side the measured value
    falls on: 'reproduced' or 'not'), off_floor (seeds above a FLOOR) and seeds_to_decide."""
    values, bounds = _values(part, claim["method"], column)
    out = {"seeds": int(values.size), "ours": float("nan"), "ci_low": float("nan"), "ci_high": float("nan"),
           "level": float("nan"), "p_value": float("nan"), "p_against": float("nan"), "censored": 0, "leans": "",
           "off_floor": float("nan"), "seeds_to_decide": float("nan"), "verdict": LACK}
    observed = np.isfinite(values)
    if claim["kind"] == "value":
        censored = int((~observed).sum())
        out["censored"] = censored
        if values.size < MIN_SEEDS or not np.all(np.isfinite(bounds)):
            return out
        mean, low, high = verdicts.t_interval(bounds, 0.90)
        slack = claim["tolerance"] * abs(claim["paper_value"])
        lower, upper = claim["paper_value"] - slack, claim["paper_value"] + slack
        p_in, p_out = verdicts.equivalence_p(*verdicts.t_parts(bounds), lower, upper)
        out |= {"ours": mean, "ci_low": low, "ci_high": high, "level": 0.90, "p_value": p_in, "p_against": p_out}
        if censored:  # the true mean lies above `mean`: only "later than the paper" can be shown
            later = verdicts.equivalence_p(*verdicts.t_parts(bounds), -math.inf, upper)[1]
            out |= {"p_value": float("nan"), "p_against": later}
            out["verdict"] = "not reproduced" if low > upper else LACK
            out["leans"] = "not" if mean > upper else ""
            return out
        out["verdict"] = {"inside": "reproduced", "outside": "not reproduced", "open": LACK}[
            verdicts.equivalence(low, high, lower, upper)]
        inside = lower <= mean <= upper
        out["leans"] = "reproduced" if inside else "not"
        distance = min(mean - lower, upper - mean) if inside else max(lower - mean, mean - upper)
        if out["verdict"] == LACK:
            out["seeds_to_decide"] = _seeds_needed(values.size, (high - low) / 2, distance)
        return out
    other, other_bounds = _values(part, claim["versus"], column)
    if claim.get("paired"):  # a censored seed (no value) leaves the reading undecided: no bound stands in for it
        values, other = paired_values(part, claim["method"], claim["versus"], column)
        bounds, other_bounds, observed = values, other, np.isfinite(values)
    other_observed = np.isfinite(other)
    n = min(values.size, other.size)
    out |= {"seeds": int(n), "censored": int((~observed).sum() + (~other_observed).sum())}
    if n < MIN_SEEDS or not (np.all(np.isfinite(bounds)) and np.all(np.isfinite(other_bounds))):
        return out
    floor = FLOOR.get(claim["metric"])
    if floor is not None:
        out["off_floor"] = int(np.sum(values != floor) + np.sum(other != floor))
        if out["off_floor"] == 0:  # every seed at the floor: nothing to compare
            return out | {"ours": 0.0, "ci_low": 0.0, "ci_high": 0.0, "level": 0.95}
    if claim["kind"] == "close":  # |method - versus| <= tolerance (x versus's mean with `relative`)
        diff, low, high = verdicts.welch_interval(other, values, level=0.90)
        tol = claim["tolerance"] * (abs(other.mean()) if claim.get("relative") else 1.0)
        verdict = {"inside": "reproduced", "outside": "not reproduced", "open": LACK}[
            verdicts.equivalence(low, high, -tol, tol)]
        p_in, p_out = verdicts.equivalence_p(*verdicts.welch_parts(other, values), -tol, tol)
        out |= {"ours": diff, "ci_low": low, "ci_high": high, "level": 0.90, "verdict": verdict,
                "p_value": p_in, "p_against": p_out,
                "leans": "reproduced" if abs(diff) <= tol else "not"}
        if verdict == LACK:
            out["seeds_to_decide"] = _seeds_needed(n, (high - low) / 2, abs(tol - abs(diff)))
        return out
    if claim["kind"] == "less":  # method < factor x versus: is factor x versus the larger?
        factor = float(claim.get("factor", 1.0))
        big, big_seen, small, small_seen = factor * other_bounds, other_observed, bounds, observed
    else:  # more: method > versus
        big, big_seen, small, small_seen = bounds, observed, other_bounds, other_observed
    if claim.get("paired"):  # per seed: the sign-flip test and the t interval of the differences
        p_yes, p_no = verdicts.sign_flip_p(big - small, seed), verdicts.sign_flip_p(small - big, seed)
        diff, low, high = verdicts.t_interval(big - small, level=0.95)
    elif column in CENSORED:  # over the horizon both sides were watched (`common_horizon`)
        factor = float(claim.get("factor", 1.0)) if claim["kind"] == "less" else 1.0
        budgets, other_budgets = _budgets(part, claim["method"], column), _budgets(part, claim["versus"], column)
        if claim["kind"] == "less":
            big, big_seen, small, small_seen = common_horizon(big, big_seen, factor * other_budgets, small, small_seen,
                                                              budgets)
        else:
            big, big_seen, small, small_seen = common_horizon(big, big_seen, budgets, small, small_seen,
                                                              other_budgets)
        out["censored"] = int((~big_seen).sum() + (~small_seen).sum())
        p_yes = verdicts.gehan_p(big, big_seen, small, small_seen, seed)
        p_no = verdicts.gehan_p(small, small_seen, big, big_seen, seed)
        diff, low, high = _difference_ci(big, small, statistic, reps, seed)
    else:
        p_yes = verdicts.permutation_p(big, small, statistic, seed)
        p_no = verdicts.permutation_p(small, big, statistic, seed)
        diff, low, high = _difference_ci(big, small, statistic, reps, seed)
    # decided where the exact test and the interval shown agree (neither says more than the other; a rejection of
    # the test alone is already at most ALPHA likely under the null)
    verdict = ("reproduced" if p_yes <= verdicts.ALPHA and low > 0 else
               "not reproduced" if p_no <= verdicts.ALPHA and high < 0 else LACK)
    out |= {"ours": diff, "ci_low": low, "ci_high": high, "level": 0.95, "p_value": min(p_yes, 1.0),
            "p_against": min(p_no, 1.0), "verdict": verdict,
            "leans": "reproduced" if diff > 0 else ("not" if diff < 0 else "")}
    if verdict == LACK and not out["censored"]:
        out["seeds_to_decide"] = _seeds_needed(n, (high - low) / 2, abs(diff))
        if claim.get("paired"):
            out["seeds_to_decide"] = max(out["seeds_to_decide"], PAIRED_MIN_SEEDS)
    return out


def decided_by(row: dict, episodes: np.ndarray, paper_episodes: float | None) -> str:
    """What would decide an undecided reading, in words: a longer budget (where a seed was censored, or the metric
    sat at its floor, before the paper's own number of episodes), 'undecidable at the paper's budget' (where that
    happened at or beyond it), '~N seeds', or '> 1000 seeds: no difference to find'; with fewer than MIN_SEEDS seeds
    (a study still running) nothing was tested: '≥ MIN_SEEDS seeds'."""
    if row["verdict"] != LACK:
        return ""
    if row.get("seeds", MIN_SEEDS) < MIN_SEEDS:
        return f"≥ {MIN_SEEDS} seeds"
    floor = np.isfinite(row.get("off_floor", np.nan)) and row["off_floor"] < MIN_SEEDS
    if row.get("censored") or floor or not np.isfinite(row.get("ours", np.nan)):
        if paper_episodes is not None and episodes.size and episodes.min() >= paper_episodes:
            return "undecidable at the paper's budget"
        return "a longer budget"
    n = row.get("seeds_to_decide", float("nan"))
    if np.isnan(n):
        return f"≥ {MIN_SEEDS} seeds"
    if n > SEED_CAP:
        return f"> {SEED_CAP} seeds: no difference to find"
    return f"~{int(n)} seeds"


def break_even_p(claim: dict, part: pd.DataFrame) -> float:
    """For a suggestion-count claim against PHRL: the probability at which PHRL, asking on its logged gate-open
    steps, would spend what the method spent (x 1 / factor): the claim holds for any PHRL p above it."""
    if claim["metric"] != "advice_total" or claim.get("versus") != "phrl" or claim["kind"] != "less":
        return float("nan")
    spent = part.loc[part["method"] == claim["method"], "advice_total"].mean()
    watched = part.loc[part["method"] == "phrl", "monitoring_steps"].mean()
    return float(spent / (float(claim.get("factor", 1.0)) * watched)) if watched > 0 else float("nan")


def one_seed_out(claim: dict, part: pd.DataFrame, column: str, statistic: str, verdict: str, reps: int = 2000,
                 seed: int = 0) -> str:
    """A referee's check of a decided verdict: the reading judged again with each seed of either method left out.
    'holds' where every such judgement gives `verdict`; 'falls without <method> seed <s>, ...' naming the seeds
    whose removal changes it; 'untestable at N seeds' where leaving one out drops a method below MIN_SEEDS (the
    verdict then rests on every seed); '' for an undecided verdict."""
    if verdict not in ("reproduced", "not reproduced"):
        return ""
    methods = list(dict.fromkeys([claim["method"]] + ([claim["versus"]] if claim["kind"] != "value" else [])))
    sizes = [int((part["method"] == m).sum()) for m in methods]
    if min(sizes) - 1 < (PAIRED_MIN_SEEDS if claim.get("paired") else MIN_SEEDS):  # no verdict is possible then
        return f"untestable at {min(sizes)} seeds"
    falls, part = [], part.reset_index(drop=True)  # row labels unique whatever frames `part` was joined from
    for method in methods:
        for index, row in part[part["method"] == method].iterrows():
            if judge_reading(claim, part.drop(index), column, statistic, reps, seed)["verdict"] != verdict:
                falls.append(f"{method} seed {row['seed']}")
    return "holds" if not falls else "falls without " + ", ".join(falls)


def early_phase(claim: dict, steps: np.ndarray, paper_steps: float | None) -> bool:
    """Is this a claim about the end of training (END_OF_TRAINING) judged on runs of at most EARLY_SHARE of the
    paper's env steps (`steps`: each involved seed's logged steps; a run of exactly a quarter is an early phase)?"""
    return bool(claim["metric"] in END_OF_TRAINING and paper_steps and steps.size
                and steps.min() <= EARLY_SHARE * paper_steps)


def judge(claim: dict, metrics: pd.DataFrame, reps: int = 2000, seed: int = 0,
          paper_episodes: float | None = None, paper_steps: float | None = None) -> dict:
    """One claim under every reading (`readings`): the primary reading's verdict and numbers, the others'
    verdicts, whether all agree (`robust`), whether it survives leaving out any one seed (`one_seed_out`), what
    would decide it and which way it leans, the break-even p. A claim about the end of training on an early-phase
    budget (`early_phase`) keeps its numbers and reads EARLY under every reading."""
    part = metrics[metrics["task"] == claim["task"]]
    out = {k: claim.get(k) for k in ("id", "task", "source", "kind", "metric", "text", "paper_value")}
    involved = part[part["method"].isin([claim["method"], claim.get("versus", claim["method"])])]
    episodes = involved["episodes"]
    listed = readings(claim)
    if "evaluations" in involved and (involved["evaluations"] == 0).any():  # no evaluations: their readings go
        listed = tuple(r for r in listed if r[1] not in EVALUATED) or listed
    judged = [judge_reading(claim, part, column, statistic, reps, seed) for _, column, statistic in listed]
    early = early_phase(claim, involved["steps"].to_numpy(float) if "steps" in involved else np.array([]),
                        paper_steps)
    if early:
        judged = [row | {"verdict": EARLY, "seeds_to_decide": float("nan")} for row in judged]
    primary = judged[0]
    out |= {k: v for k, v in primary.items() if k != "off_floor"}
    out["paired"] = bool(claim.get("paired"))
    out["check"] = bool(claim.get("check"))
    out["reading"] = listed[0][0] + (PAIRED_READING if out["paired"] else "")
    out["why"] = PRIMARY_WHY.get(claim["metric"], "") if len(listed) > 1 else ""
    out["other_readings"] = "; ".join(f"{name}: {row['verdict']}" for (name, _, _), row in zip(listed[1:], judged[1:]))
    out["robust"] = all(row["verdict"] == primary["verdict"] for row in judged)
    out["one_seed_out"] = one_seed_out(claim, part, listed[0][1], listed[0][2], primary["verdict"], reps, seed)
    out["decided_by"] = decided_by(primary, episodes.to_numpy(float), paper_episodes)
    if early:
        out["decided_by"] = (f"runs of more than {EARLY_SHARE:.0%} of the paper's length "
                             f"({EARLY_SHARE * paper_steps:,.0f} env steps)")
    if out["decided_by"] and not out["decided_by"].startswith("~"):
        out["seeds_to_decide"] = float("nan")
    out["break_even_p"] = break_even_p(claim, part)
    return out


def headline(verdict: str, q_value: float, q_against: float) -> str:
    """A claim's verdict under the study's false-discovery rule: 'reproduced' only where its q (the family's
    Benjamini-Hochberg q of its p) is at most ALPHA, 'not reproduced' likewise with the q of the opposite test;
    a verdict its own test gave that does not survive the rule reads NOMINAL_ONLY; the rest as they are."""
    if verdict == "reproduced":
        return verdict if q_value <= verdicts.ALPHA else NOMINAL_ONLY
    if verdict == "not reproduced":
        return verdict if q_against <= verdicts.ALPHA else NOMINAL_ONLY
    return verdict


def judge_all(claims: list[dict], metrics: pd.DataFrame, tasks: list[str], reps: int, seed: int,
              paper_episodes: dict[str, float | None] | None = None,
              paper_steps: dict[str, float | None] | None = None) -> pd.DataFrame:
    """Verdicts for the claims whose task and methods were run (`judge`); the others say they were not run.
    paper_episodes: task -> the episodes the paper's figures span (what "a longer budget" is measured against);
    paper_steps: task -> the paper's length in env steps (what an early phase is measured against; not used
    where every claim run is the study's own, source "extension": those ask about the study's budget, not the
    end of the paper's training).

    The claims judged here (not an early phase, not unrun; design checks, `check`, too: a larger family is the
    more cautious one) are one family: `q_value` is the Benjamini-Hochberg q of
    each claim's p for 'reproduced' over the family, `q_against` that of its p for 'not reproduced' (every claim
    is judged at 5% on its own: a verdict with q above 0.05 would not survive a false-discovery-rate control), and
    `headline` the verdict under that rule (`headline`)."""
    rows = []
    methods = set(metrics["method"])

    def runs(claim):
        return claim["task"] in tasks and claim["method"] in methods and claim.get("versus", claim["method"]) in methods

    if all(c.get("source") == "extension" for c in claims if runs(c)):
        paper_steps = None  # a study of its own claims only (the zoo) asks them at its own budget: no early phase
    for claim in claims:
        if runs(claim):
            rows.append(judge(claim, metrics, reps, seed, (paper_episodes or {}).get(claim["task"]),
                              (paper_steps or {}).get(claim["task"])))
        else:
            rows.append({k: claim.get(k) for k in ("id", "task", "source", "kind", "metric", "text", "paper_value")}
                        | {"seeds": 0, "censored": 0, "verdict": "not run in this profile",
                           "paired": bool(claim.get("paired")), "check": bool(claim.get("check"))})
    table = pd.DataFrame(rows, columns=None if rows else ["id", "task", "source", "kind", "metric", "text",
                                                          "paper_value", "seeds", "censored", "verdict", "paired",
                                                          "check"])
    for column in ("p_value", "p_against"):
        if column not in table:
            table[column] = np.nan
    family = ~table["verdict"].isin([EARLY, "not run in this profile"])
    for column, q in (("p_value", "q_value"), ("p_against", "q_against")):
        table[q] = verdicts.fdr_q(table[column].where(family).to_numpy(float))
    table["headline"] = [headline(v, q, qa) for v, q, qa in zip(table["verdict"], table["q_value"],
                                                                  table["q_against"])]
    return table
