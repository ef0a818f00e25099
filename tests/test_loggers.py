"""The ecosystem's views of a run: TensorBoard event files read back by tensorboard itself, per-episode evaluation
returns beside evals.csv, and both through the Python API."""

import importlib.util

import numpy as np
import pandas as pd
import pytest

import qdp
from conftest import TINY

pytestmark = pytest.mark.skipif(importlib.util.find_spec("tensorboard") is None,
                                reason="tensorboard not installed (the [test] extra installs it)")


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


def test_the_rliable_export_is_read_by_rliable(tmp_path):
    from rliable import library, metrics

    from qdp.cli import main

    for method in ("td3", "phrl"):
        qdp.train("pendulum", method, out=tmp_path / "results" / "pendulum" / method, seeds=(0, 1), total_steps=400,
                  settings={**TINY, "eval_every": 200, "eval_episodes": 2}, quiet=True)
    assert main(["export", str(tmp_path / "results"), "--out", str(tmp_path / "scores")]) == 0
    data = np.load(tmp_path / "scores.npz")
    assert data["tasks"].tolist() == ["pendulum"] and data["methods"].tolist() == ["phrl", "td3"]
    runs = qdp.load_runs(tmp_path / "results")
    last = runs.evals[runs.evals["step"] == 400].set_index(["method", "seed"])["return_raw_mean"]
    assert data["td3"].shape == (2, 1) and data["td3"][:, 0].tolist() == last["td3"].tolist()
    assert data["curve_td3"].shape == (2, 1, 2) and data["steps_pendulum"].tolist() == [200, 400]
    scores = {m: data[m] for m in data["methods"]}
    point, interval = library.get_interval_estimates(scores, lambda x: np.array([metrics.aggregate_iqm(x)]), reps=50)
    assert set(point) == {"phrl", "td3"} and interval["td3"].shape == (2, 1)
