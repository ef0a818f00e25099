"""Curves, success rates and summaries from per-seed logs (docs/method.md §5). Arrays in, arrays out.

Shapes: a run table is the concatenation of episodes.csv files with `method` and `seed` columns.
Curves are aligned on the training-episode index (1-based); a seed that has fewer episodes than
another contributes only where it has data.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from qdp.engine.runlog import ADDED_COLUMNS, EPISODE_COLUMNS, EVAL_COLUMNS
from qdp.plugins import method_labels
from qdp.runfiles import seed_dir

STILL_ADVISING = 0.9
"""Advice in the last 10% of a run's episodes means it had not stopped: its last episode is unknown (NaN)."""

METHOD_LABELS = {**method_labels(), "phrl-matched": "PHRL (matched)"}
"""The methods' display names (the paper's for its four, a plugin method's registered label, and the
budget-matched PHRL's), for figures and the report."""


class LogError(ValueError):
    """A log file is missing, empty or lacks columns; the message names the file."""


def read_episodes(path: Path, method: str, seed: int, columns: list[str] = EPISODE_COLUMNS) -> pd.DataFrame:
    """One episodes.csv (or evals.csv, with `columns`) with `method` and `seed` columns added; checks the columns."""
    path = Path(path)
    if not path.is_file():
        raise LogError(f"missing log {path} (method {method}, seed {seed})")
    try:
        table = pd.read_csv(path, encoding="utf-8")
    except (UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
        raise LogError(f"log {path} is not a readable CSV file ({type(err).__name__}): damaged?") from None
    missing = [c for c in columns if c not in table.columns and c not in ADDED_COLUMNS]
    if missing:
        raise LogError(f"log {path} lacks columns: {', '.join(missing)}")
    if table.empty:
        raise LogError(f"log {path} has no episodes")
    for column in ADDED_COLUMNS:  # logs recorded before a column existed: unknown there
        if column in columns and column not in table.columns:
            table[column] = float("nan")
    return table.assign(method=method, seed=seed)


def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing mean over up to `window` values (the first values average what exists). (T,) -> (T,)."""
    values = np.asarray(values, dtype=float)
    csum = np.cumsum(np.insert(values, 0, 0.0))
    idx = np.arange(1, len(values) + 1)
    start = np.maximum(idx - window, 0)
    return (csum[idx] - csum[start]) / (idx - start)


def seed_matrix(table: pd.DataFrame, column: str, index: str = "episode") -> pd.DataFrame:
    """Pivot one method's rows to (index value) x (seed)."""
    return table.pivot_table(index=index, columns="seed", values=column, aggfunc="last").sort_index()


def mean_ci(matrix: np.ndarray, z: float = 1.96) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean and normal 95% interval over seeds, ignoring NaN. (T, S) -> three (T,) arrays.

    With one seed the interval has zero width (nothing to estimate it from).
    """
    matrix = np.asarray(matrix, dtype=float)
    count = np.sum(~np.isnan(matrix), axis=1)
    mean = np.nanmean(matrix, axis=1)
    std = np.where(count > 1, np.nanstd(matrix, axis=1, ddof=min(1, matrix.shape[1] - 1)), 0.0)
    half = z * std / np.sqrt(np.maximum(count, 1))
    return mean, mean - half, mean + half


def success_rates(table: pd.DataFrame) -> pd.DataFrame:
    """Fraction of training episodes that succeeded, per method and seed."""
    return table.groupby(["method", "seed"])["success"].mean().rename("success_rate").reset_index()


def last_advice_episode(episode: np.ndarray, advice: np.ndarray) -> float:
    """Last episode with advice: 0 if none, NaN if advice came in the last 10% of episodes (not stopped)."""
    episode, advice = np.asarray(episode), np.asarray(advice)
    if not (advice > 0).any():
        return 0.0
    last = float(episode[advice > 0].max())
    return float("nan") if last > STILL_ADVISING * len(episode) else last


def summary(table: pd.DataFrame, window: int = 10) -> pd.DataFrame:
    """One row per method: final moving-average return, success rate, advice totals (mean and std over seeds).

    last_advice_episode follows `last_advice_episode`: NaN when any seed was still being advised;
    still_advised_seeds counts those seeds.
    """
    rows = []
    for method, part in table.groupby("method", sort=False):
        per_seed = []
        for seed, run in part.groupby("seed"):
            run = run.sort_values("episode")
            per_seed.append({
                "seed": seed,
                "final_return": moving_average(run["return_raw"].to_numpy(), window)[-1],
                "success_rate": run["success"].mean(),
                "advice_total": run["advice"].sum(),
                "episodes": len(run),
                "last_advice_episode": last_advice_episode(run["episode"], run["advice"]),
            })
        frame = pd.DataFrame(per_seed)
        row = {"method": method, "seeds": len(frame)}
        for col in ("final_return", "success_rate", "advice_total", "episodes", "last_advice_episode"):
            # skipna=False: one seed still advising makes the method's last advised episode unknown
            row[f"{col}_mean"] = frame[col].mean(skipna=False)
            row[f"{col}_std"] = frame[col].std(ddof=1, skipna=False) if len(frame) > 1 else 0.0
        row["still_advised_seeds"] = int(frame["last_advice_episode"].isna().sum())
        rows.append(row)
    return pd.DataFrame(rows)


def split_by_task(paths: list[str], tasks: list[str], methods: list[str],
                  seeds: dict[str, list[int]]) -> list[tuple[str, list[str]]]:
    """Cut a task-major list of logs (each task's methods x its own seeds) into (task, logs) pairs."""
    out, start = [], 0
    for task in tasks:
        n = len(methods) * len(seeds[task])
        out.append((task, list(paths[start:start + n])))
        start += n
    if start != len(paths):
        raise LogError(f"expected {start} logs for tasks {list(tasks)}, got {len(paths)}")
    return out


def read_runs(paths: list[str], methods: list[str], seeds: list[int], kind: str = "episodes") -> pd.DataFrame:
    """Concatenate logs listed method-major, seed-minor (the order rules/common.smk gives).

    kind: "episodes" (episodes.csv columns) or "evals" (evals.csv columns).
    """
    pairs = [(m, s) for m in methods for s in seeds]
    if len(paths) != len(pairs):
        raise LogError(f"expected {len(pairs)} logs for methods {methods} x seeds {seeds}, got {len(paths)}")
    for path, (method, seed) in zip(paths, pairs):  # a log in its run's own folders names what it holds
        folder = Path(path).parent
        if (re.fullmatch(r"seed\d+", folder.name) and folder.name != seed_dir("", seed).name) or (
                folder.parent.name in methods and folder.parent.name != method):
            raise LogError(f"{path}: listed as {method} seed {seed} (logs go method-major, seed-minor, in the order "
                           f"of methods {methods} and seeds {seeds})")
    columns = EPISODE_COLUMNS if kind == "episodes" else EVAL_COLUMNS
    return pd.concat([read_episodes(p, m, s, columns) for p, (m, s) in zip(paths, pairs)], ignore_index=True)
