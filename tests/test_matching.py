"""Budget-matched PHRL: the p and cap derived from finished runs, checked by hand."""

import math

import pandas as pd
import pytest

from qdp.study.matching import match_advice, set_args


def run(lengths, r_episode, advice):
    return pd.DataFrame({"length": lengths, "r_episode": r_episode, "advice": advice})


def test_match_advice_by_hand():
    a = run([100, 100], [-9.0, -9.0], [10, 20])     # 30 advice, 200 gated steps
    b = run([100, 100], [-9.0, 99.0], [40, 10])     # 50 advice, 200 gated steps (episode 2 started at -9)
    record = match_advice([a, b], threshold=0.0)
    assert record["matched_totals"] == [30, 50] and record["matched_gate_open_steps"] == [200, 200]
    assert record["set"] == {"advice.bernoulli_p": 0.2, "advice.advice_budget": 40}
    assert set_args(record) == "advice.bernoulli_p=0.2 advice.advice_budget=40"


def test_match_advice_rounds_half_up_and_caps_p_at_one():
    record = match_advice([run([10], [0.0], [11]), run([10], [0.0], [12])], threshold=1.0)
    assert record["set"]["advice.advice_budget"] == 12 and record["set"]["advice.bernoulli_p"] == 1.0
    assert math.isclose(record["mean_total"], 11.5)


def test_match_advice_needs_runs():
    with pytest.raises(ValueError, match="no runs"):
        match_advice([], threshold=0.0)
