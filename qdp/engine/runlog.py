"""Per-seed CSV logs (episodes.csv, evals.csv): their columns and the append-only writer."""

from __future__ import annotations

import csv
import hashlib
import os
from pathlib import Path

from qdp.errors import ConfigError

EPISODE_COLUMNS = [
    "episode", "step", "length", "return", "return_raw", "success", "advice", "advice_cumulative",
    "queries", "queries_cumulative", "rejected_gap", "abstained", "switches", "sigma", "disagreement_mean",
    "r_episode", "wall_time",
]
"""Columns of episodes.csv (docs/method.md §5): `return` is the training (shaped) return, `return_raw` the env's;
`switches` the context switches of the episode (steps prompted right after a step that was not)."""
ADDED_COLUMNS = ("switches",)
"""Columns added after runs were recorded (2026-12-17): a log written without them goes on without them when its
run resumes, and the study reads them as NaN there."""

EVAL_COLUMNS = ["step", "episodes", "return_mean", "return_std", "return_raw_mean", "return_raw_std",
                "success_rate", "wall_time"]
"""Columns of evals.csv: deterministic evaluation of the seed's current actor."""
EVAL_RETURN_COLUMNS = ["step", "episode", "reset_seed", "return", "return_raw", "success"]
"""Columns of eval_returns.csv: each evaluation episode's own return (what rliable and openrlbenchmark aggregate),
one row per episode, beside evals.csv's mean and std."""


class CsvLog:
    """Appends rows to a CSV file with a fixed header; `truncate_to` rolls back to a checkpointed size.

    Constructing one touches no file (a run builds its logs before it holds its folder's lock, and a rerun that
    finishes an interrupted publish must not recreate a log that was already moved); the file is created with its
    header, or an existing (resumed) one's header is adopted, at the first call that needs the file.
    """

    def __init__(self, path: Path, columns: list[str]):
        self.path, self.columns, self._ready = Path(path), columns, False

    def _open(self) -> None:
        if self._ready:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if not self.path.exists() or self.path.stat().st_size == 0:
            with self.path.open("w", newline="") as f:
                csv.writer(f).writerow(self.columns)
        else:  # a resumed run's log: keep writing the columns its header has
            with self.path.open(newline="") as f:
                header = next(csv.reader(f), [])
            if header != self.columns:
                if header != [c for c in self.columns if c in header] or \
                        set(self.columns) - set(header) - set(ADDED_COLUMNS):
                    raise ConfigError(f"{self.path} has the columns {header}, not {self.columns}: not a log of this "
                                      "run")
                self.columns = header
        self._ready = True

    def reset(self) -> None:
        """Back to the header alone (a run that starts over must not keep a killed attempt's rows)."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.path.open("w", newline="") as f:
            csv.writer(f).writerow(self.columns)
        self._ready = True

    def write(self, row: dict) -> None:
        self._open()
        with self.path.open("a", newline="") as f:
            csv.writer(f).writerow([_fmt(row[c]) for c in self.columns])

    def size(self) -> int:
        self._open()
        return self.path.stat().st_size

    def sync(self) -> None:
        """Force the rows written so far onto the disk (before a checkpoint records this file's size)."""
        self._open()
        with self.path.open("rb") as f:
            os.fsync(f.fileno())

    def digest(self, size: int) -> str:
        """SHA-256 (hex) of the file's first `size` bytes: the rows a checkpoint covers."""
        with self.path.open("rb") as f:
            return hashlib.sha256(f.read(size)).hexdigest()

    def truncate_to(self, size: int) -> None:
        """Drop the rows written after a checkpoint; a file shorter than `size` is refused, never padded."""
        if self.size() < size:
            raise ValueError(f"{self.path} holds {self.size()} bytes, fewer than the {size} the checkpoint recorded")
        with self.path.open("r+b") as f:
            f.truncate(size)


def _fmt(value) -> str:
    if isinstance(value, float):
        return repr(round(value, 6)) if value == value else "nan"
    return str(value)
