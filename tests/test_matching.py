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
    assert record["set"] == {"advice.bernoulli_p": 0.2, "advice.advice_cap": 40}
    assert set_args(record) == "advice.bernoulli_p=0.2 advice.advice_cap=40"


def test_match_advice_rounds_half_up_and_caps_p_at_one():
    record = match_advice([run([10], [0.0], [11]), run([10], [0.0], [12])], threshold=1.0)
    assert record["set"]["advice.advice_cap"] == 12 and record["set"]["advice.bernoulli_p"] == 1.0
    assert math.isclose(record["mean_total"], 11.5)


def test_match_advice_needs_runs():
    with pytest.raises(ValueError, match="^no runs to match$"):
        match_advice([], threshold=0.0)


def test_match_advice_record_and_rounding():
    # 1 advice over 3 gated steps: p = 1/3 to six digits; a one-step gated run still has a rate
    record = match_advice([run([3], [-5.0], [1])], threshold=0.0)
    assert record["set"] == {"advice.bernoulli_p": 0.333333, "advice.advice_cap": 1}
    assert (record["mean_gate_open_steps"], record["return_gate"]) == (3.0, 0.0)
    assert match_advice([run([1], [-5.0], [1])], threshold=0.0)["set"]["advice.bernoulli_p"] == 1.0
    # runs that logged no episode were never gated: nothing to spend, p 0 (not a division by zero)
    empty = match_advice([run([], [], [])], threshold=0.0)
    assert empty["set"] == {"advice.bernoulli_p": 0.0, "advice.advice_cap": 0}
