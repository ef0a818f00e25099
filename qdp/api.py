"""The Python API: train a run, evaluate a policy, read runs and studies as tidy pandas frames.

    import qdp
    runs = qdp.train("pendulum", "qdp-hrl", out="runs/pendulum/qdp-hrl", seeds=(0, 1), total_steps=20_000)
    runs.episodes.groupby("seed")["return_raw"].max()

`qdp train`, `qdp evaluate` and the Snakemake rules call the same functions; docs/python_api.md shows each with an
example the tests run.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from qdp import runfiles as files
from qdp.config import make_config, upgrade
from qdp.errors import ConfigError
from qdp.exports import FORMATS

RUN_FILES = {"episodes": files.EPISODES, "evals": files.EVALS, "eval_returns": files.EVAL_RETURNS}
"""The per-seed logs `load_runs` reads (qdp.engine.runlog holds their columns)."""


@dataclass
class Runs:
    """Tidy frames of one or more runs: `episodes` (one row per training episode, episodes.csv's columns),
    `evals` (one row per evaluation, evals.csv's) and `eval_returns` (one row per evaluation episode, its own return:
    eval_returns.csv), each with `task`, `method` and `seed` columns and `run` (the folder the seed's logs are in);
    `configs` maps each run folder to its recorded config (a dict)."""

    episodes: pd.DataFrame
    evals: pd.DataFrame
    eval_returns: pd.DataFrame = field(default_factory=pd.DataFrame)
    configs: dict[str, dict] = field(default_factory=dict)

    def summary(self, window: int = 10) -> pd.DataFrame:
        """Per (task, method, seed): episodes, steps, the last `window` episodes' mean raw return, the advice
        taken, and the last evaluation's mean raw return."""
        keys = ["task", "method", "seed"]
        last = self.episodes.groupby(keys).tail(window).groupby(keys)["return_raw"].mean().rename(
            f"return_last{window}")
        grouped = self.episodes.groupby(keys)
        out = pd.concat([grouped["episode"].max().rename("episodes"), grouped["step"].max().rename("steps"), last,
                         grouped["advice"].sum().rename("advice")], axis=1)
        if not self.evals.empty:
            out = out.join(self.evals.groupby(keys).tail(1).set_index(keys)["return_raw_mean"].rename("last_eval"))
        return out.reset_index()


def train(task: str, method: str = "td3", *, out: str | Path, seeds=(0,), total_steps: int = 10_000,
          settings: dict[str, object] | None = None, expert: str | Path | None = None, force: bool = False,
          checkpoint_every: int = files.CHECKPOINT_EVERY, device: str | None = None, quiet: bool = False) -> Runs:
    """Train `method` on `task` for `total_steps` env steps per seed, the seeds batched in one process, into `out`
    (its `seed<k>/` folders), and return the run as `Runs`.

    settings: config keys to values (`{"advice.queue_prefill": 10, "plugin.aim.delta": 0.05}`; `qdp keys` lists
    them); expert: the advisor's policy file (default: the shipped experts/<task>/); force: train again over a
    completed run (else a completed run of the same config is read back as it is, and one of another config is a
    ConfigError); checkpoint_every: env steps between checkpoints (a killed run resumes from the last one when
    called again). Bad input raises qdp.errors.ConfigError naming it."""
    from qdp.engine.rundir import AlreadyComplete, RunDir
    from qdp.engine.train import Trainer
    from qdp.tasks import get_card

    card = get_card(task)
    overrides = {**(settings or {}), "task": task, "method": method, "seeds": tuple(seeds),
                 "total_steps": total_steps}
    if device:
        overrides["device"] = device
    for key in ("task", "method", "seeds", "total_steps", "device"):
        if settings and key in settings:
            raise ConfigError(f"settings give '{key}', which is train()'s own argument; pass it as {key}=")
    if checkpoint_every <= 0:
        raise ConfigError(f"checkpoint_every must be > 0, got {checkpoint_every}")
    config = make_config(overrides)
    out = Path(out)
    if RunDir.completion_marker(out, config.seeds).exists() and not force:
        RunDir(out, config.seeds).check_completed(config, expert)
        if not quiet:
            print(f"{out} already holds a completed run of this config; read back (force=True trains it again)",
                  file=sys.stderr)
        return load_runs(out)
    trainer = Trainer(config, card, out, expert=expert, checkpoint_every=checkpoint_every,
                      skip_if_complete=not force)
    try:
        trainer.run()
    except AlreadyComplete:  # by another process meanwhile, or an interrupted publish finished here
        pass
    finally:
        trainer.close()
    return load_runs(out)


def evaluate(policy: str | Path, task: str, episodes: int = 10, seed: int = files.RECORD_EVAL_SEED) -> dict:
    """Evaluate a policy file (an expert.pt or a run's final.pt) deterministically on `task` for `episodes`
    episodes from reset seeds seed, seed + 1, ...: {task, policy, episodes, first_reset_seed, mean, std, stderr,
    shaped_mean, returns (the raw return of each episode)}."""
    import numpy as np

    from qdp.engine.evaluate import Evaluator, eval_reset_seeds
    from qdp.engine.policy_io import load_policy
    from qdp.tasks import env_dims, get_card

    card = get_card(task)
    if episodes <= 0:
        raise ConfigError(f"episodes must be > 0, got {episodes}")
    if seed < 0:
        raise ConfigError(f"seed must be >= 0 (a reset seed), got {seed}")
    obs_dim, act_dim = env_dims(card)
    actor = load_policy(Path(policy), card.id, obs_dim, act_dim)
    evaluator = Evaluator(card, 1, actor.weights[0].device)
    try:
        result = evaluator.run(actor, eval_reset_seeds(seed, episodes))
    finally:
        evaluator.close()
    raw = result["return_raw"][0]
    return {"task": card.id, "policy": str(policy), "episodes": episodes, "first_reset_seed": seed,
            "mean": float(raw.mean()), "std": float(raw.std()),
            "stderr": float(raw.std(ddof=1) / np.sqrt(len(raw))) if len(raw) > 1 else float("nan"),
            "shaped_mean": float(result["return"][0].mean()), "returns": [float(x) for x in raw]}


def load_runs(folder: str | Path) -> Runs:
    """Every completed seed under `folder` (a run's `--out`, a method's folder, or a whole study's results tree) as
    tidy frames: each `seed<k>/` folder with an episodes.csv and a config.json record. A folder holding none is a
    ConfigError; a damaged log is one that names its file."""
    from qdp.study.runs import read_episodes

    folder = Path(folder)
    if not folder.is_dir():
        raise ConfigError(f"{folder} is not a folder")
    seeds = sorted(p.parent for p in folder.rglob(RUN_FILES["episodes"])
                   if p.parent.name.startswith("seed") and not any(part.startswith(".") for part in
                                                                    p.relative_to(folder).parts))
    if not seeds:
        raise ConfigError(f"{folder} holds no completed run (no seed<k>/{RUN_FILES['episodes']} with a config.json "
                          "beside it; a run in progress keeps its logs in a hidden .partial-* folder)")
    frames = {kind: [] for kind in RUN_FILES}
    configs = {}
    for seed_dir in seeds:
        record = _record(seed_dir)
        config = upgrade(record["config"])
        seed = int(seed_dir.name[len("seed"):])
        configs[str(seed_dir)] = config
        # a study's results/<study>/<task>/<method>/seed<k>: the folder names the method (a variant's own name)
        study_layout = seed_dir.parent.parent.name == config["task"]
        method = seed_dir.parent.name if study_layout else config["method"]
        for kind, name in RUN_FILES.items():
            if kind != "episodes" and not (seed_dir / name).exists():  # (runs recorded before the file existed)
                continue
            table = read_episodes(seed_dir / name, method, seed, columns=[])
            frames[kind].append(table.assign(task=config["task"], run=str(seed_dir)))
    lead = ["task", "method", "seed"]

    def tidy(parts: list[pd.DataFrame]) -> pd.DataFrame:
        if not parts:
            return pd.DataFrame(columns=lead)
        table = pd.concat(parts, ignore_index=True)
        return table[lead + [c for c in table.columns if c not in lead]]

    return Runs(tidy(frames["episodes"]), tidy(frames["evals"]), tidy(frames["eval_returns"]), configs)


def load_study(config: str | Path, root: str | Path = ".") -> Runs:
    """The runs of a Snakemake study config (config/replication.yaml, a study of your own) as tidy frames: its
    results folder `<root>/results/<name>/` (root: the folder Snakemake runs in, the project's) read by
    `load_runs`, restricted to the study's tasks and methods (a variant's rows carry the variant's name)."""
    import yaml

    from qdp.study.design import StudyConfig

    path = Path(config)
    try:
        study = StudyConfig.from_dict(yaml.safe_load(path.read_text()) or {})
    except OSError as exc:
        raise ConfigError(f"study config {path}: {exc.strerror}") from None
    runs = load_runs(Path(root) / "results" / study.name)
    keep = {"task": set(study.tasks), "method": set(study.methods)}
    for name in RUN_FILES:
        table = getattr(runs, name)
        if not table.empty:
            setattr(runs, name, table[table["task"].isin(keep["task"]) & table["method"].isin(keep["method"])]
                    .reset_index(drop=True))
    return runs


def _record(seed_dir: Path) -> dict:
    path = seed_dir / files.RECORD
    try:
        record = json.loads(path.read_text())
        record["config"]["task"], record["config"]["method"]
    except (OSError, ValueError, KeyError, TypeError):
        raise ConfigError(f"{path} is missing or not a run record (JSON with config.task and config.method); "
                          "is this a run folder?") from None
    return record


def export(folder: str | Path, out: str | Path | None = None, format: str = "rliable", entity: str = "qdp",
           project: str | None = None) -> Path:
    """Write the runs under `folder` for another library (qdp.exports holds the formats). `rliable`: an .npz (`out`)
    of rliable's score matrices (seeds, tasks) per method and the evaluation curves; every method must have the same
    seeds on every task. `openrlbenchmark`: its offline dataset under out/<entity>/<project>/ (project: the
    folder's name by default; out: openrlbenchmark's own `dataset` folder by default, where `python -m
    openrlbenchmark.rlops --offline --scan-history` reads it; docs/python_api.md). Returns what it wrote."""
    from qdp import exports

    if format not in FORMATS:
        raise ConfigError(f"unknown export format '{format}'; known: {', '.join(FORMATS)}")
    if format == "rliable" and out is None:
        raise ConfigError("the rliable export needs the file to write (--out FILE.npz)")
    runs = load_runs(folder)
    if format == "rliable":
        if runs.evals.empty:
            raise ConfigError(f"{folder}: its runs hold no evaluations (evals.csv) to export")
        return exports.rliable(runs, Path(out))
    return exports.openrlbenchmark(runs, out, entity, project or Path(folder).resolve().name)
