"""Runs written for other libraries (`qdp export`, `qdp.export`): rliable's score matrices and openrlbenchmark's
offline dataset. Each takes the tidy frames `qdp.load_runs` reads."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from qdp import runfiles
from qdp.errors import ConfigError
from qdp.files import atomic_write, write_json

FORMATS = ("rliable", "openrlbenchmark")
"""What `qdp export --format` writes."""

ORB_EPISODE = {"step": "global_step", "wall_time": "_runtime", "return_raw": "charts/episodic_return",
               "length": "charts/episodic_length"}
"""episodes.csv's columns under CleanRL's names (what openrlbenchmark plots by default); the others go in as
`episode/<column>`."""
ORB_EVAL = {"step": "global_step", "wall_time": "_runtime", "return_raw_mean": "eval/episodic_return",
            "success_rate": "eval/success_rate"}
"""evals.csv's columns in openrlbenchmark's run table; the others go in as `eval/<column>`."""


def rliable(runs, out: Path) -> Path:
    """An .npz whose array `<method>` is rliable's score matrix (seeds, tasks) of each seed's last evaluation (mean
    raw return), with `tasks` and `methods` naming the axes and `curve_<method>` (seeds, tasks, evaluations) the
    evaluations at the env steps in `steps_<task>`; every method must have the same seeds on every task (rliable's
    matrices are full)."""
    import numpy as np

    evals = runs.evals
    tasks, methods = sorted(evals["task"].unique()), sorted(evals["method"].unique())
    arrays = {"tasks": np.array(tasks), "methods": np.array(methods)}
    for method in methods:
        mine = evals[evals["method"] == method]
        seeds = {task: sorted(mine[mine["task"] == task]["seed"].unique()) for task in tasks}
        if len({tuple(s) for s in seeds.values()}) != 1:
            raise ConfigError(f"method {method} has other seeds on other tasks ({seeds}); rliable needs the same "
                              "seeds on every task")
        curves = mine.pivot_table(index=["seed", "step"], columns="task", values="return_raw_mean")
        steps = {task: sorted(mine[mine["task"] == task]["step"].unique()) for task in tasks}
        if len({len(s) for s in steps.values()}) == 1:  # the same number of evaluations on every task
            arrays[f"curve_{method}"] = np.stack([
                np.stack([curves.loc[seed][task].dropna().to_numpy() for task in tasks]) for seed in seeds[tasks[0]]])
        last = mine.sort_values("step").groupby(["seed", "task"])["return_raw_mean"].last().unstack("task")
        arrays[method] = last[tasks].to_numpy()
        for task in tasks:
            arrays[f"steps_{task}"] = np.array(steps[task])
    out = Path(out) if str(out).endswith(".npz") else Path(f"{out}.npz")  # (what np.savez would name it)
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savez(out, **arrays)
    return out


def openrlbenchmark(runs, out: Path | None, entity: str, project: str) -> Path:
    """openrlbenchmark's offline dataset under out/<entity>/<project>/ (out None: openrlbenchmark's own `dataset`
    folder, the one its `rlops --offline` command reads): `offline.sqlite` (its run table, written
    with openrlbenchmark's own models) and per seed a folder <run id>/ with `run.json` and `run_df.csv` (the
    episodes and evaluations against `global_step`). A run's config holds `env_id` (the task's name here),
    `gym_id`, `exp_name` (the method), `seed` and the recorded config; exporting again replaces the runs."""
    try:
        import openrlbenchmark as orb
        import peewee
        from openrlbenchmark.offline_db import OfflineRun, OfflineRunTag, Tag, database_proxy
    except ImportError:
        raise ConfigError("the openrlbenchmark export needs openrlbenchmark: pip install openrlbenchmark==0.3.1 "
                          "(or the project's [log] extra)") from None
    folder = (Path(orb.__path__[0]) / "dataset" if out is None else Path(out)) / entity / project
    folder.mkdir(parents=True, exist_ok=True)
    db = peewee.SqliteDatabase(str(folder / "offline.sqlite"))
    database_proxy.initialize(db)
    with db.bind_ctx([OfflineRun, Tag, OfflineRunTag]):
        db.create_tables([OfflineRun, Tag, OfflineRunTag])
        for (run_folder, task, method, seed), episodes in runs.episodes.groupby(["run", "task", "method", "seed"]):
            evals = runs.evals[runs.evals["run"] == run_folder] if not runs.evals.empty else runs.evals
            record = json.loads((Path(run_folder) / runfiles.RECORD).read_text())
            where = hashlib.sha1(str(Path(run_folder).resolve()).encode()).hexdigest()[:6]  # (two studies' seed 0)
            run_id = f"{task}-{method}-seed{seed}-{where}"
            config = {**flat(runs.configs[run_folder]), "env_id": task, "exp_name": method, "seed": int(seed),
                      "gym_id": record.get("task_card", {}).get("make", task)}
            attrs = {"id": run_id, "name": f"{task}/{method}/seed{seed}", "state": "finished", "url": "",
                     "path": [entity, project, run_id], "project": project, "entity": entity, "config": config}
            (folder / run_id).mkdir(exist_ok=True)
            user = {"username": entity, "name": entity}
            write_json(folder / run_id / "run.json", {**attrs, "tags": [], "user": user})
            table = run_table(episodes, evals)
            atomic_write(folder / run_id / "run_df.csv", table.to_csv)
            OfflineRun.delete().where(OfflineRun.id == run_id).execute()
            OfflineRun.create(username=entity, **attrs)
    db.close()
    return folder


def run_table(episodes, evals):
    """One seed's episodes and evaluations (DataFrames) as one table sorted by `global_step` (openrlbenchmark's
    run_df)."""
    import pandas as pd

    lead = {"task", "method", "seed", "run", "episode"}

    def named(table, names: dict, prefix: str):
        keep = [c for c in table.columns if c not in lead]
        return table[keep].rename(columns={c: names.get(c, f"{prefix}/{c}") for c in keep})

    parts = [named(episodes, ORB_EPISODE, "episode")] + ([named(evals, ORB_EVAL, "eval")] if not evals.empty else [])
    return pd.concat(parts, ignore_index=True).sort_values("global_step", kind="stable").reset_index(drop=True)


def flat(config: dict, prefix: str = "") -> dict:
    """A nested config as dotted keys (`td3.lr`), the way openrlbenchmark's query filters name them."""
    out = {}
    for key, value in config.items():
        if isinstance(value, dict):
            out.update(flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = list(value) if isinstance(value, tuple) else value
    return out
