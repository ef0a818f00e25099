"""The names of the files and folders a run writes, and the defaults of how it writes them, each spelt here once:
the engine (qdp.engine.rundir, lifecycle, pretrain), the study side (status, cost), the API, the Snakemake rules
and the scripts all read them from here. Imports nothing, so any layer may use it.

A run's `--out` holds `config.json` (the record of the last seed group) and per seed `seed<k>/` with the files
below; while a seed group trains, everything lives in its work folder `.partial-s<seeds>/` (seeds joined by `-`:
the name that runs in progress have on disk, so it does not change; Snakemake's rule and log names join seeds by
`_`, qdp.study.layout.seed_tag).
"""

from __future__ import annotations

from pathlib import Path

EPISODES = "episodes.csv"
"""One row per training episode (qdp.engine.runlog.EPISODE_COLUMNS); the last seed's, published last, marks a
completed run."""
EVALS = "evals.csv"
"""One row per deterministic evaluation (its mean and std)."""
EVAL_RETURNS = "eval_returns.csv"
"""One row per evaluation episode."""
RECORD = "config.json"
"""A run's record: the resolved config, what it effectively used, versions, git revision, CPU."""
POLICY = "final.pt"
"""The final actor of a seed."""
ADVICE_LOG = "advice_log.csv"
"""A person's prompts and answers (qdp.engine.advice.log)."""
CHECKPOINT = "state.pt"
"""The work folder's checkpoint."""
JOURNAL = "publish.json"
"""The work folder's publish journal: what is left to publish after a fault."""
LOCK = "lock"
"""The work folder's lock file (one process trains into it at a time)."""
WORK_PREFIX = ".partial-s"
"""The start of a work folder's name (`.partial-s0-1-2`)."""

CHECKPOINT_EVERY = 10_000
"""Env steps between two checkpoints by default (`qdp train --checkpoint-every`, a study's `checkpoint_every`)."""
RECORD_EVAL_SEED = 100_000
"""First reset seed of an expert record's evaluation episodes (episode i uses RECORD_EVAL_SEED + i), and of
`qdp evaluate` by default."""


def seed_dir(root: str | Path, seed: int) -> Path:
    """A seed's folder under a run's `--out` or its work folder: `seed<k>/`."""
    return Path(root) / f"seed{seed}"


def work_dir(out: str | Path, seeds) -> Path:
    """The work folder of a seed group under `out`: `.partial-s0-1-2`."""
    return Path(out) / f"{WORK_PREFIX}{'-'.join(map(str, seeds))}"
