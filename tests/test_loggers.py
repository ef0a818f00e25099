"""The ecosystem's views of a run: TensorBoard event files read back by tensorboard itself, offline W&B runs decoded
with wandb's own record schema, per-episode evaluation returns beside evals.csv, all through the Python API."""

import importlib.util
import json
import os
import sqlite3
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import qdp
from conftest import TINY

pytestmark = pytest.mark.skipif(importlib.util.find_spec("tensorboard") is None,
                                reason="tensorboard not installed (the [test] extra installs it)")
needs_wandb = pytest.mark.skipif(importlib.util.find_spec("wandb") is None,
                                 reason="wandb not installed (the [test] extra installs it)")


def wandb_history(folder: Path) -> dict[str, list[dict]]:
    """The history rows of every offline W&B run under folder, by run id, in the order logged (a resumed run's
    folders in the order they were written). wandb 0.32 has no Python reader of its .wandb files (its Go core reads
    them), so the framing (leveldb's log format: 32 KiB blocks, 7-byte chunk headers after a 7-byte ':W&B' header)
    is read here and each record decoded with wandb's own protobuf schema."""
    from wandb.proto import wandb_internal_pb2 as pb

    rows: dict[str, list[dict]] = {}
    for path in sorted(folder.glob("wandb/offline-run-*/run-*.wandb")):
        data, pos, chunks = path.read_bytes(), 7, b""
        assert data[:4] == b":W&B"
        while pos + 7 <= len(data):
            if 32768 - pos % 32768 < 7:  # a block's tail too short for a header: padding
                pos += 32768 - pos % 32768
                continue
            length, kind = int.from_bytes(data[pos + 4:pos + 6], "little"), data[pos + 6]
            body, pos = data[pos + 7:pos + 7 + length], pos + 7 + length
            chunks = body if kind in (1, 2) else chunks + body  # full, first | middle, last
            if kind not in (1, 4):
                continue
            record = pb.Record()
            record.ParseFromString(chunks)
            if record.HasField("history"):
                row = {item.key or "/".join(item.nested_key): json.loads(item.value_json)
                       for item in record.history.item}
                rows.setdefault(path.stem.removeprefix("run-"), []).append(row)
    return rows


def test_tensorboard_holds_the_csv_logs_scalars_and_eval_returns_their_episodes(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    runs = qdp.train("pendulum", "td3", out=tmp_path / "run", seeds=(0, 1), total_steps=600,
                     settings={**TINY, "eval_every": 200, "eval_episodes": 3, "log.tensorboard": str(tmp_path / "tb")})
    for seed in (0, 1):
        events = EventAccumulator(str(tmp_path / "tb" / "pendulum" / "td3" / f"seed{seed}"))
        events.Reload()
        episodes = runs.episodes[runs.episodes["seed"] == seed]
        logged = events.Scalars("episode/return_raw")
        assert [e.step for e in logged] == episodes["step"].tolist()
        assert np.allclose([e.value for e in logged], episodes["return_raw"], rtol=1e-6)
        evals = runs.evals[runs.evals["seed"] == seed]
        assert [e.step for e in events.Scalars("eval/return_raw_mean")] == [200, 400, 600]
        per_episode = runs.eval_returns[runs.eval_returns["seed"] == seed]
        assert len(per_episode) == 9 and per_episode["episode"].tolist() == [1, 2, 3] * 3
        means = per_episode.groupby("step")["return_raw"].mean()
        assert np.allclose(means.to_numpy(), evals["return_raw_mean"].to_numpy())
        assert "disagreement_mean" not in {t.split("/")[1] for t in events.Tags()["scalars"]}  # NaN: not written


def test_a_resumed_run_purges_the_steps_it_runs_again(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from qdp.config import make_config
    from qdp.engine.train import Interrupted, Trainer
    from qdp.tasks import get_card

    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0,), "total_steps": 1000, **TINY,
                          "log.tensorboard": str(tmp_path / "tb")})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run", checkpoint_every=400)
    trainer.on_episode = lambda t, k, row: setattr(t, "_stop", t.step >= 600)  # stops at 600: checkpoint at 600
    with pytest.raises(Interrupted):
        trainer.run()
    trainer.close()
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run", checkpoint_every=400)
    trainer.run()
    trainer.close()
    events = EventAccumulator(str(tmp_path / "tb" / "pendulum" / "td3" / "seed0"))
    events.Reload()
    steps = [e.step for e in events.Scalars("episode/return_raw")]
    episodes = pd.read_csv(tmp_path / "run" / "seed0" / "episodes.csv")
    assert steps == episodes["step"].tolist()  # each episode once


@needs_wandb
def test_offline_wandb_runs_hold_the_csv_logs_scalars_at_their_global_step(tmp_path):
    runs = qdp.train("pendulum", "td3", out=tmp_path / "run", seeds=(0, 1), total_steps=600, quiet=True,
                     settings={**TINY, "eval_every": 200, "eval_episodes": 2, "log.wandb": str(tmp_path / "wb")})
    history = wandb_history(tmp_path / "wb")
    assert len(history) == 2
    for seed in (0, 1):
        [(run_id, rows)] = [(i, r) for i, r in history.items() if f"-seed{seed}-" in i]
        episodes = runs.episodes[runs.episodes["seed"] == seed]
        logged = [r for r in rows if "episode/return_raw" in r]
        assert [r["global_step"] for r in logged] == episodes["step"].tolist()
        assert np.allclose([r["episode/return_raw"] for r in logged], episodes["return_raw"])
        evals = runs.evals[runs.evals["seed"] == seed]
        assert [r["global_step"] for r in rows if "eval/return_raw_mean" in r] == [200, 400, 600]
        assert np.allclose([r["eval/return_raw_mean"] for r in rows if "eval/return_raw_mean" in r],
                           evals["return_raw_mean"])
        assert not any("episode/disagreement_mean" in r for r in rows)  # NaN for TD3: not written


@needs_wandb
def test_a_killed_wandb_run_logs_each_step_once_after_its_resume(tmp_path):
    from qdp.config import make_config
    from qdp.engine.train import Trainer
    from qdp.tasks import get_card

    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0,), "total_steps": 1000, **TINY,
                          "log.wandb": str(tmp_path / "wb")})

    def crash(trainer, k, row):
        if trainer.step >= 600:  # after the checkpoint at 400: its rows past 400 are not final
            raise RuntimeError("killed")

    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run", checkpoint_every=400, on_episode=crash)
    with pytest.raises(RuntimeError, match="killed"):
        trainer.run()
    trainer.close()
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run", checkpoint_every=400)
    trainer.run()
    trainer.close()
    [rows] = wandb_history(tmp_path / "wb").values()  # one run id over both attempts
    assert len(list((tmp_path / "wb" / "wandb").glob("offline-run-*"))) == 2
    episodes = pd.read_csv(tmp_path / "run" / "seed0" / "episodes.csv")
    assert [r["global_step"] for r in rows if "episode/return_raw" in r] == episodes["step"].tolist()  # once each


@pytest.fixture(scope="module")
def two_methods(tmp_path_factory):
    """A tiny study's results tree: TD3 and PHRL on Pendulum, two seeds each, three evaluations."""
    results = tmp_path_factory.mktemp("study") / "results" / "mystudy"
    for method in ("td3", "phrl"):
        qdp.train("pendulum", method, out=results / "pendulum" / method, seeds=(0, 1), total_steps=600,
                  settings={**TINY, "eval_every": 200, "eval_episodes": 2}, quiet=True)
    return results


def test_the_rliable_export_is_read_by_rliable(two_methods, tmp_path):
    from rliable import library, metrics

    from qdp.cli import main

    assert main(["export", str(two_methods), "--out", str(tmp_path / "scores")]) == 0
    data = np.load(tmp_path / "scores.npz")
    assert data["tasks"].tolist() == ["pendulum"] and data["methods"].tolist() == ["phrl", "td3"]
    runs = qdp.load_runs(two_methods)
    last = runs.evals[runs.evals["step"] == 600].set_index(["method", "seed"])["return_raw_mean"]
    assert data["td3"].shape == (2, 1) and data["td3"][:, 0].tolist() == last["td3"].tolist()
    assert data["curve_td3"].shape == (2, 1, 3) and data["steps_pendulum"].tolist() == [200, 400, 600]
    scores = {m: data[m] for m in data["methods"]}
    point, interval = library.get_interval_estimates(scores, lambda x: np.array([metrics.aggregate_iqm(x)]), reps=50)
    assert set(point) == {"phrl", "td3"} and interval["td3"].shape == (2, 1)


@pytest.mark.skipif(importlib.util.find_spec("openrlbenchmark") is None,
                    reason="openrlbenchmark not installed (the [test] extra installs it)")
def test_the_openrlbenchmark_export_is_read_by_its_rlops_command(two_methods, tmp_path, monkeypatch):
    """openrlbenchmark's own command, offline, reads the export from its dataset folder (here pointed at a
    temporary one) and prints each method's return as we compute it: the mean over seeds of each seed's last 100
    episodes, ± their population std."""
    import subprocess
    import sys

    import openrlbenchmark

    from qdp.cli import main

    monkeypatch.setattr(openrlbenchmark, "__path__", [str(tmp_path), *openrlbenchmark.__path__])  # dataset: tmp/
    export = ["export", str(two_methods), "--format", "openrlbenchmark"]  # (no --out: openrlbenchmark's folder)
    assert main(export) == 0 and main(export) == 0
    with sqlite3.connect(tmp_path / "dataset" / "qdp" / "mystudy" / "offline.sqlite") as db:  # (before rlops: it
        assert db.execute("select count(*) from offlinerun").fetchone() == (4,)  # rewrites the rows it reads)
    point_at_dataset = ("import runpy, sys, openrlbenchmark; openrlbenchmark.__path__.insert(0, sys.argv.pop(1)); "
                        "sys.argv[0] = 'rlops'; runpy.run_module('openrlbenchmark.rlops', run_name='__main__')")
    subprocess.run([sys.executable, "-c", point_at_dataset, str(tmp_path), "--offline", "--scan-history",
                    "--filters", "?we=qdp&wpn=mystudy&ceik=env_id&cen=exp_name&metric=charts/episodic_return",
                    "td3", "phrl", "--env-ids", "pendulum", "--output-filename", str(tmp_path / "compare")],
                   check=True, capture_output=True, env={**os.environ, "MPLBACKEND": "Agg", "WANDB_MODE": "offline"},
                   timeout=600)
    table = pd.read_csv(tmp_path / "compare.csv", index_col=0)
    episodes = qdp.load_runs(two_methods).episodes
    for method in ("td3", "phrl"):
        per_seed = episodes[episodes["method"] == method].groupby("seed")["return_raw"].apply(
            lambda r: r.tail(100).mean())
        expected = f"{per_seed.mean():.2f} ± {per_seed.std(ddof=0):.2f}"
        assert table.loc["pendulum", f"qdp/mystudy/{method} ({{}})"] == expected
