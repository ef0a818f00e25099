"""Statistics on tiny hand-made arrays."""

import math

import numpy as np
import pandas as pd
import pytest

from qdp.study import stats


def test_normalise_random_is_zero_expert_is_one():
    out = stats.normalise(np.array([[-1200.0, 100.0], [-150.0, 200.0]]), [-1200.0, -100.0], [-150.0, 200.0])
    np.testing.assert_allclose(out, [[0.0, 2 / 3], [1.0, 1.0]])


def test_interval_estimates_of_constant_scores_are_exact():
    scores = {"a": np.full((4, 2), 0.5), "b": np.array([[0.0, 1.0], [0.0, 1.0], [0.0, 1.0], [0.0, 1.0]])}
    table = stats.interval_estimates(scores, reps=200, seed=0).set_index(["method", "metric"])
    assert table.loc[("a", "IQM"), "value"] == 0.5 and table.loc[("a", "IQM"), "ci_low"] == 0.5
    assert table.loc[("b", "mean"), "value"] == 0.5


def test_probability_of_improvement_extremes():
    scores = {"qdp-hrl": np.ones((3, 2)), "td3": np.zeros((3, 2)), "phrl": np.ones((3, 2))}
    table = stats.probability_of_improvement(scores, "qdp-hrl", reps=100, seed=0).set_index("versus")
    assert table.loc["td3", "probability"] == 1.0
    assert table.loc["phrl", "probability"] == 0.5  # ties count half


def test_performance_profile_fractions():
    profile = stats.performance_profile({"a": np.array([[0.1, 0.6], [0.9, 0.3]])}, np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(profile["a"], [1.0, 0.5, 0.0])


def test_convergence_episode():
    # window 1: the last dip below 0 is at episode 3, so it converges at episode 4
    assert stats.convergence_episode(np.array([-1, 1, -1, 1, 1]), 0.0, 1) == 4.0
    assert stats.convergence_episode(np.array([1, 1]), 0.0, 1) == 1.0
    assert math.isnan(stats.convergence_episode(np.array([1, -1]), 0.0, 1))


def test_monitoring_steps_uses_the_previous_average():
    episodes = pd.DataFrame({"length": [200, 200, 200, 200], "r_episode": [-1000.0, -700.0, -900.0, -100.0]})
    # gate before ep1 open (NaN), ep2 uses -1000 (open), ep3 uses -700 (closed), ep4 uses -900 (open)
    assert stats.monitoring_steps(episodes, -800.0) == 600


def test_bootstrap_mean_ci_brackets_the_mean_and_skips_nan():
    mean, low, high = stats.bootstrap_mean_ci(np.array([1.0, 2.0, 3.0, np.nan]), reps=500, seed=0)
    assert mean == 2.0 and 1.0 <= low <= mean <= high <= 3.0


def test_the_rliable_intervals_depend_on_the_seed_given_only():
    # rliable 1.2's stratified bootstraps draw from numpy's global RNG whatever random_state says
    rng = np.random.default_rng(3)
    scores = {"qdp-hrl": rng.random((5, 3)), "td3": rng.random((5, 3))}
    first = stats.interval_estimates(scores, reps=200, seed=0)
    np.random.seed(123)  # someone else's draws in between
    assert first.equals(stats.interval_estimates(scores, reps=200, seed=0))
    assert not first.equals(stats.interval_estimates(scores, reps=200, seed=1))
    improvement = stats.probability_of_improvement(scores, "qdp-hrl", reps=200, seed=0)
    np.random.seed(7)
    assert improvement.equals(stats.probability_of_improvement(scores, "qdp-hrl", reps=200, seed=0))


def test_an_expert_no_better_than_random_cannot_normalise():
    assert stats.normalisable(-100.0, -99.0) and not stats.normalisable(-100.0, -100.0)
    with pytest.raises(ValueError, match="^every expert must score above the random policy to normalise$"):
        stats.normalise(np.array([[0.0, 1.0]]), [0.0, 1.0], [1.0, 1.0])  # task 2: expert == random
    # a span below one is a span: Pendulum-like scales and small ones alike
    np.testing.assert_allclose(stats.normalise(np.array([0.25]), [0.0], [0.5]), [0.5])


def test_intervals_of_spread_scores_bracket_the_point():
    rng = np.random.default_rng(0)
    scores = {"a": rng.random((6, 2)), "b": rng.random((6, 2)) + 0.5}
    table = stats.interval_estimates(scores, reps=300, seed=0)
    assert list(table.columns) == ["method", "metric", "value", "ci_low", "ci_high"]
    assert (table["ci_low"] < table["value"]).all() and (table["value"] < table["ci_high"]).all()
    improvement = stats.probability_of_improvement(scores, "b", reps=300, seed=0)
    assert list(improvement.columns) == ["method", "versus", "probability", "ci_low", "ci_high"]
    row = improvement.iloc[0]
    assert (row["method"], row["versus"]) == ("b", "a") and row["ci_low"] < row["probability"] < row["ci_high"] <= 1
    empty = stats.probability_of_improvement({"b": scores["b"]}, "b", reps=10, seed=0)
    assert empty.empty and list(empty.columns) == ["method", "versus", "probability", "ci_low", "ci_high"]


def test_a_score_equal_to_tau_is_not_above_it():
    np.testing.assert_allclose(stats.performance_profile({"a": np.array([[0.5, 1.0]])}, np.array([0.5]))["a"], [0.5])


def test_a_moving_average_at_the_threshold_is_not_above_it():
    # window 1: episode 2 sits exactly at the threshold, so it is not converged there and first crosses at 3
    assert stats.convergence_episode(np.array([1.0, 0.0, 1.0]), 0.0, 1) == 3.0
    assert math.isnan(stats.convergence_episode(np.array([1.0, 0.0]), 0.0, 1))
    assert stats.first_crossing(np.array([0.0, 0.0, 1.0]), 0.0, 1) == 3.0
    assert math.isnan(stats.first_crossing(np.array([0.0, -1.0]), 0.0, 1))
    # window 2 over the first two episodes: (−1 + 3) / 2 = 1 > 0.5 at episode 2
    assert stats.first_crossing(np.array([-1.0, 3.0]), 0.5, 2) == 2.0


def test_monitoring_uses_the_average_of_exactly_the_previous_episode():
    # episode 2's gate reads episode 1's -100 (closed: at the gate is not below it), episode 3's reads episode 2's
    # -900 (open), episode 4's reads -100 (closed): the first episode and the third are watched
    episodes = pd.DataFrame({"length": [10, 20, 40, 80], "r_episode": [-100.0, -900.0, -100.0, -900.0]})
    assert stats.monitoring_steps(episodes, -100.0) == 10 + 40


def test_bootstrap_mean_ci_is_the_percentile_bootstrap_of_its_seed():
    values = np.array([0.0, 1.0, 5.0, 2.0, 9.0, 3.0])
    mean, low, high = stats.bootstrap_mean_ci(values, reps=4000, seed=5)
    means = np.random.default_rng(5).choice(values, size=(4000, values.size), replace=True).mean(axis=1)
    assert (mean, low, high) == (values.mean(), np.percentile(means, 2.5), np.percentile(means, 97.5))
    assert low < mean < high  # resampled with replacement: the means spread
    assert stats.bootstrap_mean_ci(np.array([4.0]), reps=10, seed=0) == (4.0, 4.0, 4.0)
    assert all(math.isnan(x) for x in stats.bootstrap_mean_ci(np.array([np.nan]), reps=10, seed=0))
