"""Per-seed CSV logs (episodes.csv, evals.csv), the resolved-config record, and progress output."""

from __future__ import annotations

import csv
import os
import platform
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path

from qdp.files import ROOT, file_sha256

EPISODE_COLUMNS = [
    "episode", "step", "length", "return", "return_raw", "success", "advice", "advice_cumulative",
    "queries", "queries_cumulative", "rejected_gap", "abstained", "switches", "sigma", "disagreement_mean",
    "r_episode", "wall_time",
]
"""Columns of episodes.csv (SPEC §5): `return` is the training (shaped) return, `return_raw` the env's; `switches`
the context switches of the episode (steps prompted right after a step that was not)."""
ADDED_COLUMNS = ("switches",)
"""Columns added after runs were recorded (2026-12-17): a log written without them goes on without them when its
run resumes, and the study reads them as NaN there."""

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
        else:  # a resumed run's log: keep writing the columns its header has
            with self.path.open(newline="") as f:
                header = next(csv.reader(f), [])
            if header != columns:
                if header != [c for c in columns if c in header] or set(columns) - set(header) - set(ADDED_COLUMNS):
                    raise ValueError(f"{self.path} has the columns {header}, not {columns}: not a log of this run")
                self.columns = header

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


def git_revision(ignore: tuple[str, ...] = ()) -> str:
    """The project's git revision (with '-dirty' when the tree has changes outside the `ignore` paths), or
    'unknown'."""
    root = ROOT
    try:
        rev = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no", "--", ".",
                                *(f":(exclude){path}" for path in ignore)],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return rev + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def run_record(config: dict, card, expert: Path | None, effective: dict) -> dict:
    """What a run's config.json records besides the logs: config, what it effectively ran with (fallbacks), the
    task card, versions and CPU, revision, advisor file."""
    import torch

    versions = package_versions() | {"cpu_capability": torch.backends.cpu.get_cpu_capability()}
    return {"config": config, "effective": effective, "task_card": card.__dict__, "versions": versions,
            "git": git_revision(), "expert": str(expert) if expert else None,
            "expert_sha256": file_sha256(expert) if expert else None}


@contextmanager
def stop_requests(request_stop):
    """Within the block, SIGTERM and SIGINT call request_stop(signum, frame) instead of ending the process
    (the loop checkpoints and stops at the next step); the previous handlers come back afterwards."""
    handlers = {sig: signal.signal(sig, request_stop) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)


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

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
