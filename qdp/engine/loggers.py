"""Writers beside the CSV logs, for the ecosystem's viewers: one interface (`RunLoggers`), fed the same rows as
episodes.csv, evals.csv and eval_returns.csv. `log.tensorboard=DIR` writes TensorBoard event files under
DIR/<task>/<method>/seed<k>/ (scalars `episode/<column>` and `eval/<column>` at the env step); the CSVs stay the
run's record, these are views of it.
"""

from __future__ import annotations

import math
from pathlib import Path

from qdp.errors import ConfigError

SKIP = ("episode", "step", "wall_time")
"""Columns that are the x-axis or bookkeeping, not scalars to plot."""


class Writers:
    """Something holding `writers` that flush and close."""

    writers: list

    def flush(self) -> None:
        for writer in self.writers:
            writer.flush()

    def close(self) -> None:
        for writer in self.writers:
            writer.close()


class TensorBoardWriter(Writers):
    """One SummaryWriter per seed; a resumed run purges the events after its checkpoint's step (the steps it runs
    again), as TensorBoard's own `purge_step` does."""

    def __init__(self, folder: Path, task: str, method: str, seeds: tuple[int, ...], resume_step: int | None):
        try:
            from torch.utils.tensorboard import SummaryWriter
        except ImportError:
            raise ConfigError("log.tensorboard needs the tensorboard package: pip install tensorboard (or the "
                              "project's [log] extra)") from None
        self.writers = [SummaryWriter(str(Path(folder) / task / method / f"seed{s}"), purge_step=resume_step)
                        for s in seeds]

    def write(self, k: int, prefix: str, row: dict, step: int) -> None:
        for name, value in row.items():
            if name not in SKIP and isinstance(value, (int, float)) and math.isfinite(value):
                self.writers[k].add_scalar(f"{prefix}/{name}", value, step)



class RunLoggers(Writers):
    """The run's optional writers (none by default): `episode(k, row)`, `evaluation(k, row)`, `flush()` (at each
    checkpoint) and `close()`."""

    def __init__(self, config=None, resume_step: int | None = None):
        """config: the RunConfig (None: no writers); resume_step: the first step a resumed run logs anew (its
        checkpoint's + 1: what a killed attempt logged from there on is dropped)."""
        self.writers = []
        if config is not None and config.log.tensorboard:
            self.writers.append(TensorBoardWriter(Path(config.log.tensorboard), config.task, config.method,
                                                  config.seeds, resume_step))

    def episode(self, k: int, row: dict) -> None:
        for writer in self.writers:
            writer.write(k, "episode", row, row["step"])

    def evaluation(self, k: int, row: dict) -> None:
        for writer in self.writers:
            writer.write(k, "eval", row, row["step"])

    def close(self) -> None:
        super().close()
        self.writers = []
