"""Aggregate statistics across tasks and seeds (rliable), human cost, and convergence. Arrays in, arrays out.

Score matrices are (seeds, tasks) per method, of expert-normalised scores
(return - random) / (expert - random): 0 is the random policy, 1 the shipped expert.
"""

from __future__ import annotations

import contextlib

import numpy as np
import pandas as pd


def normalisable(random_return: float, expert_return: float) -> bool:
    """Is a task's expert-normalised score defined, i.e. does its expert score above the random policy?"""
    return bool(expert_return > random_return)


def normalise(returns: np.ndarray, random_return: np.ndarray, expert_return: np.ndarray) -> np.ndarray:
    """Expert-normalised scores; returns (..., tasks), random/expert (tasks,)."""
    random_return, expert_return = np.asarray(random_return, float), np.asarray(expert_return, float)
    span = expert_return - random_return
    if np.any(span <= 0):
        raise ValueError("every expert must score above the random policy to normalise")
    return (np.asarray(returns, float) - random_return) / span


@contextlib.contextmanager
def _seeded(seed: int):
    """numpy's global RNG seeded inside, restored after: rliable 1.2's stratified bootstraps draw their indices
    from it (`np.random.choice`) and ignore the `random_state` they are given."""
    saved = np.random.get_state()
    np.random.seed(seed)
    try:
        yield np.random.RandomState(seed)
    finally:
        np.random.set_state(saved)


def interval_estimates(scores: dict[str, np.ndarray], reps: int, seed: int,
                       metrics: tuple[str, ...] = ("IQM", "mean")) -> pd.DataFrame:
    """IQM and/or mean with stratified-bootstrap 95% intervals per method; scores: method -> (seeds, tasks).
    Rows: method, metric, value, ci_low, ci_high."""
    from rliable import library as rly
    from rliable import metrics as rlm

    aggregate = {"IQM": rlm.aggregate_iqm, "mean": rlm.aggregate_mean}

    def chosen(x):
        return np.array([aggregate[name](x) for name in metrics])

    with _seeded(seed) as state:
        point, ci = rly.get_interval_estimates(scores, chosen, reps=reps, random_state=state)
    rows = []
    for method in scores:
        for i, name in enumerate(metrics):
            rows.append({"method": method, "metric": name, "value": point[method][i],
                         "ci_low": ci[method][0, i], "ci_high": ci[method][1, i]})
    return pd.DataFrame(rows)


def probability_of_improvement(scores: dict[str, np.ndarray], target: str, reps: int, seed: int) -> pd.DataFrame:
    """P(target > other) with a stratified-bootstrap 95% interval, for every other method."""
    from rliable import library as rly
    from rliable import metrics

    pairs = {f"{target},{other}": (scores[target], scores[other]) for other in scores if other != target}
    if not pairs:
        return pd.DataFrame(columns=["method", "versus", "probability", "ci_low", "ci_high"])
    with _seeded(seed) as state:
        point, ci = rly.get_interval_estimates(pairs, metrics.probability_of_improvement, reps=reps,
                                               random_state=state)
    rows = []
    for key in pairs:
        low, high = np.ravel(ci[key])[:2]
        rows.append({"method": target, "versus": key.split(",")[1], "probability": float(np.ravel(point[key])[0]),
                     "ci_low": float(low), "ci_high": float(high)})
    return pd.DataFrame(rows)


def performance_profile(scores: dict[str, np.ndarray], taus: np.ndarray) -> dict[str, np.ndarray]:
    """Fraction of (seed, task) runs with score > tau, per method: method -> (len(taus),)."""
    return {m: np.array([(s > t).mean() for t in taus]) for m, s in scores.items()}


def _full_window_above(returns: np.ndarray, threshold: float, window: int) -> np.ndarray:
    """Per episode: is the `window`-episode moving average above `threshold`? False before the first full window
    (the first episodes' average of what exists would let one lucky episode count as converged)."""
    from qdp.study.runs import moving_average

    above = moving_average(np.asarray(returns, float), window) > threshold
    above[: window - 1] = False
    return above


def convergence_episode(returns: np.ndarray, threshold: float, window: int) -> float:
    """First episode (1-based) after which the `window`-episode moving average (over full windows: episode
    `window` on) stays above `threshold`.

    NaN when the run never settles above it (not converged within its budget).
    """
    above = _full_window_above(returns, threshold, window)
    if not above.any() or not above[-1]:
        return float("nan")
    below = np.flatnonzero(~above)
    return float(below[-1] + 2) if below.size else 1.0


def first_crossing(returns: np.ndarray, threshold: float, window: int) -> float:
    """First episode (1-based) at which the `window`-episode moving average, over a full window, is above
    `threshold` (where a reader of the smoothed reward curve sees it reach the level; episode `window` at the
    earliest). NaN when it never gets there within the budget."""
    above = np.flatnonzero(_full_window_above(returns, threshold, window))
    return float(above[0] + 1) if above.size else float("nan")


def monitoring_steps(episodes: pd.DataFrame, gate: float) -> int:
    """Env steps during which the return gate (eq. 8) was open, i.e. a human had to watch.

    The gate during episode i uses R_episode after episode i - 1 (open before the first episode).
    `episodes` is one seed's episodes.csv sorted by episode.
    """
    previous = episodes["r_episode"].shift(1)
    open_gate = previous.isna() | (previous < gate)
    return int(episodes.loc[open_gate, "length"].sum())


def bootstrap_mean_ci(values: np.ndarray, reps: int, seed: int) -> tuple[float, float, float]:
    """Mean of finite values with a percentile-bootstrap 95% interval (NaN when none is finite)."""
    values = np.asarray(values, float)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return float("nan"), float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    means = rng.choice(values, size=(reps, values.size), replace=True).mean(axis=1)
    return float(values.mean()), float(np.percentile(means, 2.5)), float(np.percentile(means, 97.5))
