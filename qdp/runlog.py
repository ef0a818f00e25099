"""Per-seed CSV logs (episodes.csv, evals.csv), the resolved-config record, and progress output."""

from __future__ import annotations

import csv
import json
import os
import platform
import subprocess
import sys
import time
from importlib import metadata
from pathlib import Path

EPISODE_COLUMNS = [
    "episode", "step", "length", "return", "return_raw", "success", "advice", "advice_cumulative",
    "queries", "queries_cumulative", "rejected_gap", "abstained", "sigma", "disagreement_mean",
    "r_episode", "wall_time",
]
"""Columns of episodes.csv (SPEC §5): `return` is the training (shaped) return, `return_raw` the env's."""

EVAL_COLUMNS = ["step", "episodes", "return_mean", "return_std", "return_raw_mean", "return_raw_std",
                "success_rate", "wall_time"]
"""Columns of evals.csv: deterministic evaluation of the seed's current actor."""


class CsvLog:
    """Appends rows to a CSV file with a fixed header; `truncate_to` rolls back to a checkpointed size."""

    def __init__(self, path: Path, columns: list[str]):
        self.path, self.columns = Path(path), columns
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if not self.path.exists() or self.path.stat().st_size == 0:
            with self.path.open("w", newline="") as f:
                csv.writer(f).writerow(columns)

    def reset(self) -> None:
        """Back to the header alone (a run that starts over must not keep a killed attempt's rows)."""
        with self.path.open("w", newline="") as f:
            csv.writer(f).writerow(self.columns)

    def write(self, row: dict) -> None:
        with self.path.open("a", newline="") as f:
            csv.writer(f).writerow([_fmt(row[c]) for c in self.columns])

    def size(self) -> int:
        return self.path.stat().st_size

    def sync(self) -> None:
        """Force the rows written so far onto the disk (before a checkpoint records this file's size)."""
        with self.path.open("rb") as f:
            os.fsync(f.fileno())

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


def package_versions() -> dict[str, str]:
    """Versions of the packages a run's numbers depend on."""
    out = {"python": platform.python_version()}
    for name in ("torch", "gymnasium", "numpy", "box2d", "mujoco"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "absent"
    return out


def git_revision() -> str:
    """The project's git revision (with '-dirty' when the tree has changes), or 'unknown'."""
    root = Path(__file__).resolve().parent.parent
    try:
        rev = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return rev + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def write_json(path: Path, data: dict) -> None:
    """Write JSON atomically (temporary file, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, path)


class Progress:
    """A tqdm bar on a terminal, otherwise a plain line every `every_s` seconds."""

    def __init__(self, total: int, start: int, label: str, every_s: float = 30.0):
        self.total, self.label, self.every_s = total, label, every_s
        self.bar = None
        self.last = time.monotonic()
        self.last_step = start
        if sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=start, desc=label, unit="step", dynamic_ncols=True)

    def update(self, step: int, info) -> None:
        """`info` is a callable giving the status text; it is called only when something is shown."""
        if self.bar is not None:
            if step % 200 == 0:
                self.bar.n = step
                self.bar.set_postfix_str(info(), refresh=True)
            return
        now = time.monotonic()
        if now - self.last >= self.every_s:
            rate = (step - self.last_step) / max(now - self.last, 1e-9)  # since the previous line
            print(f"[{self.label}] step {step}/{self.total} ({rate:.0f} steps/s) {info()}", file=sys.stderr,
                  flush=True)
            self.last, self.last_step = now, step

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
