"""Cross-task score matrices when tasks ran different seeds."""

import numpy as np
import pandas as pd

from qdp.study.tables import score_matrices


def test_score_matrices_keep_the_seeds_every_task_ran():
    rows = [{"task": "pendulum", "method": "td3", "seed": s, "final_score": 0.1 * s} for s in range(10)]
    rows += [{"task": "walker2d", "method": "td3", "seed": s, "final_score": 1.0 + s} for s in range(3)]
    matrix = score_matrices(pd.DataFrame(rows), ["walker2d", "pendulum"], ["td3"])["td3"]
    np.testing.assert_allclose(matrix, [[1.0, 0.0], [2.0, 0.1], [3.0, 0.2]])  # columns in the order asked


def _runs(tasks, methods, seeds, returns):
    """Episode and eval tables of tiny runs: 20 episodes of 10 steps; returns[task][method] is each seed's level."""
    episodes, evals = [], []
    for task in tasks:
        for method in methods:
            for seed in seeds:
                level = returns[task][method] + seed
                for episode in range(1, 21):
                    episodes.append({"task": task, "method": method, "seed": seed, "episode": episode,
                                     "step": 10 * episode, "length": 10, "return_raw": level, "r_episode": level,
                                     "advice": int(method != "td3" and episode < 5), "queries": 1, "abstained": 0})
                evals.append({"task": task, "method": method, "seed": seed, "step": 200, "return_raw_mean": level})
    return pd.DataFrame(episodes), pd.DataFrame(evals)


def test_a_task_whose_expert_does_not_beat_random_is_left_out_of_the_normalised_statistics(capsys):
    from qdp.study.tables import compute
    from qdp.tasks import get_card

    tasks, methods, seeds = ["pendulum", "lunarlander"], ["td3", "qdp-hrl"], [0, 1, 2]
    episodes, evals = _runs(tasks, methods, seeds, {"pendulum": {"td3": -1400.0, "qdp-hrl": -1300.0},
                                                    "lunarlander": {"td3": -100.0, "qdp-hrl": 100.0}})
    experts = {"pendulum": {"expert": {"eval_mean": -1365.0}}, "lunarlander": {"expert": {"eval_mean": 200.0}}}
    randoms = {"pendulum": {"mean": -1303.0}, "lunarlander": {"mean": -200.0}}  # Pendulum's expert is worse
    result = compute(episodes, evals, {t: get_card(t) for t in tasks}, experts, randoms, {t: 200 for t in tasks},
                     methods, [], window=3, reps=50, seed=0)
    assert "pendulum: the expert's evaluation return (-1365.0) does not beat" in capsys.readouterr().err
    per_seed = result["per_seed"].set_index(["task", "method", "seed"])
    assert per_seed.loc["pendulum", "final_score"].isna().all()
    assert per_seed.loc[("lunarlander", "qdp-hrl", 1), "final_score"] == (101.0 + 200.0) / 400.0
    aggregates = result["aggregates"].set_index(["method", "metric"])
    assert set(aggregates["tasks"]) == {"lunarlander"}
    assert aggregates.loc[("td3", "mean"), "value"] == ((-100.0 + 1.0) + 200.0) / 400.0  # over lunarlander alone
    assert set(result["improvement"]["versus"]) == {"td3"}

    experts["lunarlander"]["expert"]["eval_mean"] = -300.0  # now no task can be normalised: empty, not a crash
    result = compute(episodes, evals, {t: get_card(t) for t in tasks}, experts, randoms, {t: 200 for t in tasks},
                     methods, [], window=3, reps=50, seed=0)
    assert result["aggregates"].empty and result["improvement"].empty and result["efficiency"].empty
    assert result["profile"][1] == {}
