"""Writers beside the CSV logs, for the ecosystem's viewers: one interface (`RunLoggers`), fed the same rows as
episodes.csv and evals.csv. `log.tensorboard=DIR` writes TensorBoard event files under DIR/<task>/<method>/seed<k>/
(scalars `episode/<column>` and `eval/<column>` at the env step); `log.wandb=DIR` writes one offline W&B run per
seed under DIR/wandb/ (the same scalars, against `global_step`). The CSVs stay the run's record, these are views of
it: each env step is in them once, however often the run was killed and resumed.
"""

from __future__ import annotations

import hashlib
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
        for name, value in scalars(row).items():
            self.writers[k].add_scalar(f"{prefix}/{name}", value, step)


class WandbWriter:
    """One offline W&B run per seed (nothing leaves the machine; `wandb sync DIR/wandb/offline-run-*` uploads
    them), named <task>/<method>/seed<k> in group <task>/<method>, its config the run's with `seed`. W&B cannot drop
    what it logged, so rows wait until they are final: written at each checkpoint and when the run publishes. A
    killed run's rows after its last checkpoint are never written; the resumed run (the same W&B run id, derived
    from the run's --out, in a new offline folder) logs them once."""

    def __init__(self, folder: Path, project: str, config, out: Path):
        try:
            import wandb
        except ImportError:
            raise ConfigError("log.wandb needs the wandb package: pip install wandb (or the project's [log] "
                              "extra)") from None
        from qdp.config import to_dict

        Path(folder).mkdir(parents=True, exist_ok=True)
        key = hashlib.sha1(str(Path(out).resolve()).encode()).hexdigest()[:8]
        settings = wandb.Settings(silent=True, console="off", x_disable_stats=True, disable_git=True,
                                  disable_code=True, x_save_requirements=False)
        self.runs = []
        group = f"{config.task}/{config.method}"
        for s in config.seeds:
            run = wandb.init(mode="offline", dir=str(folder), project=project, resume="allow", reinit="create_new",
                             id=f"{config.task}-{config.method}-seed{s}-{key}", name=f"{group}/seed{s}", group=group,
                             config={**to_dict(config), "seed": s}, settings=settings)
            run.define_metric("global_step")
            run.define_metric("*", step_metric="global_step")
            self.runs.append(run)
        self.pending: list[list[dict]] = [[] for _ in config.seeds]

    def write(self, k: int, prefix: str, row: dict, step: int) -> None:
        self.pending[k].append({"global_step": step, **{f"{prefix}/{n}": v for n, v in scalars(row).items()}})

    def flush(self) -> None:
        for run, rows in zip(self.runs, self.pending):
            for row in rows:
                run.log(row)
            rows.clear()

    def close(self) -> None:
        """Finish the runs; rows not yet flushed (after the last checkpoint of a run that did not publish) are
        dropped: the resumed run logs them."""
        for run in self.runs:
            run.finish()
        self.runs = []


def scalars(row: dict) -> dict:
    """A log row's finite numbers, less the x-axis and bookkeeping columns."""
    return {name: value for name, value in row.items()
            if name not in SKIP and isinstance(value, (int, float)) and math.isfinite(value)}



class RunLoggers(Writers):
    """The run's optional writers (none by default): `episode(k, row)`, `evaluation(k, row)`, `flush()` (at each
    checkpoint) and `close()`."""

    def __init__(self, config=None, resume_step: int | None = None, out: Path | None = None):
        """config: the RunConfig (None: no writers); resume_step: the first step a resumed run logs anew (its
        checkpoint's + 1: what a killed attempt logged from there on is dropped); out: the run's --out (what names
        its W&B runs, the same on every attempt)."""
        self.writers = []
        if config is not None and config.log.tensorboard:
            self.writers.append(TensorBoardWriter(Path(config.log.tensorboard), config.task, config.method,
                                                  config.seeds, resume_step))
        if config is not None and config.log.wandb:
            self.writers.append(WandbWriter(Path(config.log.wandb), config.log.wandb_project, config, out))

    def episode(self, k: int, row: dict) -> None:
        for writer in self.writers:
            writer.write(k, "episode", row, row["step"])

    def evaluation(self, k: int, row: dict) -> None:
        for writer in self.writers:
            writer.write(k, "eval", row, row["step"])

    def close(self) -> None:
        super().close()
        self.writers = []
