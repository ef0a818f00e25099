"""The verdict rules of claims.csv on hand-made per-seed metrics: permutation and Gehan tests for less/more,
equivalence tests for value/close, the readings of each metric, remedies, leanings and the break-even p."""

import numpy as np
import pandas as pd
import pytest
from test_claims import ROW, claim_of, metrics, pair

from qdp.study.claims import LACK, judge, judge_all


def test_first_crossing_and_staying_above_are_two_readings_of_convergence():
    from qdp.study.stats import convergence_episode, first_crossing

    returns = np.array([0, 60, 70, 10, 0, 80, 90, 95], float)  # window 1: above 50 at 2-3, dips, above from 6
    assert first_crossing(returns, 50, 1) == 2.0 and convergence_episode(returns, 50, 1) == 6.0
    assert np.isnan(first_crossing(np.zeros(5), 50, 1)) and np.isnan(convergence_episode(np.zeros(5), 50, 1))
    assert first_crossing(returns, 50, 2) == 3.0  # moving averages 0, 30, 65, ...


def test_less_is_an_exact_permutation_test_over_seeds():
    claim = claim_of("less", "advice_total", versus="phrl", source="Fig. 10")
    row = judge(claim, metrics((1, 1, 1), (1, 1, 1)), reps=200)  # advice 10, 12, 11 against 50, 55, 60
    assert set(row) == ROW
    assert row["verdict"] == "reproduced" and row["p_value"] == pytest.approx(1 / 20) and row["robust"]
    assert row["ours"] == pytest.approx(55 - 11) and row["level"] == 0.95 and row["leans"] == "reproduced"
    assert row["break_even_p"] == pytest.approx(11 / 100)  # QDP-HRL's 11 advice over PHRL's 100 gate-open steps
    overlap = judge(claim, metrics((1, 1, 1), (1, 1, 1), phrl_advice=(11.5, 55, 60)), reps=200)
    assert overlap["verdict"] == LACK and overlap["p_value"] == pytest.approx(2 / 20)  # {10, 11, 11.5} ties it
    assert overlap["decided_by"].startswith("~") and overlap["leans"] == "reproduced"
    wrong = judge(claim, metrics((1, 1, 1), (1, 1, 1), qdp_advice=(70, 80, 90)))
    assert wrong["verdict"] == "not reproduced" and wrong["leans"] == "not"
    half = judge(claim | {"factor": 0.5}, metrics((1, 1, 1), (1, 1, 1), qdp_advice=(26, 27, 28)))  # vs 25-30
    assert half["verdict"] == LACK and half["ours"] == pytest.approx(27.5 - 27)
    assert half["break_even_p"] == pytest.approx(27 / (0.5 * 100))
    assert np.isnan(judge(claim_of("less", "advice_total"), metrics((1, 1, 1), (1, 1, 1)))["break_even_p"])  # td3


def test_convergence_readings_use_gehans_test_on_censored_seeds():
    # first crossing: qdp at 40-42, td3 never (censored at 300 episodes); stays above: every seed censored
    table = metrics((np.nan,) * 3, (np.nan,) * 3)
    table["convergence_first"] = [40, 41, 42, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan]
    table["convergence_first_steps"] = 100 * table["convergence_first"]  # td3 censored at 300 x 100 steps
    table["convergence_eval"] = table["convergence_first"] + 5  # the agent alone passes a little later
    row = judge(claim_of("less", "convergence"), table)
    assert row["reading"] == "first crossing" and row["verdict"] == "reproduced"
    assert row["p_value"] == pytest.approx(1 / 20) and row["censored"] == 3
    assert row["other_readings"] == (f"stays above to the end: {LACK}; first crossing, in env steps: reproduced; "
                                     "first evaluation above it (the agent alone): reproduced")
    assert not row["robust"]
    unevaluated = judge(claim_of("less", "convergence"), table.assign(evaluations=0))  # eval_every = 0: no reading
    assert "agent alone" not in unevaluated["other_readings"]
    # earlier in episodes, but in episodes so long that td3's whole run (30 000 steps) ends first: no order known
    table["convergence_first_steps"] = [40_000, 41_000, 42_000] + [np.nan] * 6
    assert f"in env steps: {LACK};" in judge(claim_of("less", "convergence"), table)["other_readings"]
    table["convergence_first_steps"] = 100 * table["convergence_first"]
    assert "env steps" not in judge(claim_of("value", "convergence", paper_value=40, tolerance=0.25), table)[
        "other_readings"]  # the paper's value is in episodes
    # the method censored, the other side seen before its bound: only "later" can be shown
    table["convergence_first"] = [np.nan, np.nan, np.nan, 40, 41, 42, 40, 41, 42]
    assert judge(claim_of("less", "convergence"), table)["verdict"] == "not reproduced"
    # both censored: no pair's order is known
    table["convergence_first"] = np.nan
    both = judge(claim_of("less", "convergence"), table)
    assert both["verdict"] == LACK and both["decided_by"] == "a longer budget" and np.isnan(both["seeds_to_decide"])
    at_paper = judge(claim_of("less", "convergence"), table, paper_episodes=300)  # runs as long as the paper's
    assert at_paper["decided_by"] == "undecidable at the paper's budget"
    assert judge(claim_of("less", "convergence"), table, paper_episodes=301)["decided_by"] == "a longer budget"
    # two seeds of one side (a study still running): nothing is tested, and more seeds are what it needs first
    two = judge(claim_of("less", "convergence"), table[~((table["method"] == "td3") & (table["seed"] == 2))])
    assert two["seeds"] == 2 and two["verdict"] == LACK and two["decided_by"] == "≥ 3 seeds"


def test_value_claims_are_equivalence_tests_on_a_t_interval():
    claim = claim_of("value", "advice_total", paper_value=100, tolerance=0.25)  # margin 75 to 125
    exact = judge(claim, pair((100, 100, 100), (0, 0, 0)))
    assert exact["verdict"] == "reproduced" and (exact["ci_low"], exact["ci_high"]) == (100, 100)
    assert exact["level"] == 0.90 and exact["robust"] and exact["decided_by"] == ""
    assert judge(claim, pair((125, 125, 125), (0, 0, 0)))["verdict"] == "reproduced"  # the margin's edge is inside
    assert judge(claim, pair((125.5, 125.5, 125.5), (0, 0, 0)))["verdict"] == "not reproduced"
    wide = judge(claim, pair((60, 100, 140), (0, 0, 0)))  # t(0.95, 2) x 40 / sqrt(3) = 67.4: 32.6 to 167.4
    assert wide["verdict"] == LACK and wide["ci_low"] == pytest.approx(100 - 67.44, abs=0.01)
    assert wide["leans"] == "reproduced" and wide["decided_by"].startswith("~")
    assert judge(claim, pair((60, 100), (0, 0)))["verdict"] == LACK  # two seeds
    conv = claim_of("value", "convergence", paper_value=100, tolerance=0.25)
    late = metrics((np.nan,) * 3, (1, 1, 1), episodes=300)
    censored = judge(conv, late)  # never crossed within 300 episodes: later than 125 for certain
    assert censored["verdict"] == "not reproduced" and censored["censored"] == 3 and censored["ours"] == 300
    short = judge(conv, metrics((np.nan,) * 3, (1, 1, 1), episodes=100))  # bound 100 < 125: could still be inside
    assert short["verdict"] == LACK and short["decided_by"] == "a longer budget"


def test_close_claims_are_equivalence_tests_on_a_welch_interval():
    claim = claim_of("close", "advice_total", tolerance=1.0)
    assert judge(claim, pair((2, 2, 2), (3, 3, 3)))["verdict"] == "reproduced"  # difference 1, no spread: inside
    assert judge(claim, pair((2, 2, 2), (3.01, 3.01, 3.01)))["verdict"] == "not reproduced"
    noisy = judge(claim, pair((1.5, 2, 2.5), (2, 2.5, 3)))
    assert noisy["verdict"] == LACK and noisy["leans"] == "reproduced" and noisy["level"] == 0.90
    relative = claim_of("close", "advice_total", tolerance=0.1, relative=True)
    assert judge(relative, pair((95, 95, 95), (100, 100, 100)))["verdict"] == "reproduced"  # within 10% of 100
    assert judge(relative, pair((85, 85, 85), (100, 100, 100)))["verdict"] == "not reproduced"
    success = judge(claim_of("close", "success_rate", tolerance=0.1), pair((0.5,) * 3, (0.5,) * 3, "success_rate"))
    assert success["reading"] == "mean over seeds"  # the equivalence test compares means: no median reading


def test_success_rates_are_read_by_their_median_and_a_floor_asks_for_budget():
    claim = claim_of("more", "success_rate")
    row = judge(claim, pair((0.5, 0.6, 0.7, 0.8), (0.1, 0.2, 0.3, 0.4), "success_rate"))
    assert row["reading"] == "median over seeds" and row["verdict"] == "reproduced" and row["robust"]
    assert row["ours"] == pytest.approx(0.4) and "box plots" in row["why"]
    # swapping a's lowest with b's highest seed keeps both medians, so 2 of C(8, 4) = 70 splits are as extreme...
    assert row["p_value"] == pytest.approx(2 / 70)
    # ... and at 3 seeds 2 of 20: a median reading needs 4 seeds per method to reach the 5% level at all
    three = judge(claim, metrics((1, 1, 1), (1, 1, 1), qdp_success=(0.5, 0.6, 0.7), td3_success=(0.1, 0.2, 0.3)))
    assert three["p_value"] == pytest.approx(2 / 20) and three["verdict"] == LACK
    assert three["other_readings"] == "mean over seeds: reproduced" and not three["robust"]
    zero = judge(claim, metrics((1, 1, 1), (1, 1, 1), qdp_success=(0, 0, 0), td3_success=(0, 0, 0)))
    assert zero["verdict"] == LACK and zero["decided_by"] == "a longer budget"
    one = judge(claim, metrics((1, 1, 1), (1, 1, 1), qdp_success=(0.001, 0, 0), td3_success=(0, 0, 0)),
                paper_episodes=300)  # one successful episode: a floor in effect, and the runs had the paper's length
    assert one["verdict"] == LACK and one["decided_by"] == "undecidable at the paper's budget"
    # medians say nothing where two of three seeds sit at zero on each side
    split = judge(claim, metrics((1, 1, 1), (1, 1, 1), qdp_success=(0, 0, 0.9), td3_success=(0, 0, 0.1)))
    assert split["ours"] == 0 and split["leans"] == "" and split["verdict"] == LACK


def test_final_scores_are_read_off_the_training_curve_first():
    table = pair((0.2, 0.3, 0.4), (0.5, 0.6, 0.7), "final_score_train")
    table["final_score"] = [0.9, 0.8, 0.7, 0.1, 0.2, 0.3, -1e9]  # the last evaluation says the opposite
    table["final_score_last3"] = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, -1e9]
    row = judge(claim_of("more", "final_score"), table)
    assert row["reading"] == "last 10% of training episodes" and row["verdict"] == "not reproduced"
    assert row["other_readings"] == ("last evaluation: reproduced; mean of the last 3 evaluations: "
                                     f"{LACK}") and not row["robust"]
    assert "training return" in row["why"]


def test_remedies_say_when_seeds_cannot_help():
    same = judge(claim_of("more", "advice_total"), pair((1.0, 2.0, 3.0), (1.0, 2.0, 3.0)))
    assert same["verdict"] == LACK and same["decided_by"] == "> 1000 seeds: no difference to find"
    near = judge(claim_of("more", "advice_total"), pair((1.0, 2.0, 3.0), (1.1, 2.1, 3.1)))
    assert near["decided_by"] == "> 1000 seeds: no difference to find" and near["leans"] == "not"
    some = judge(claim_of("more", "advice_total"), pair((2.0, 3.0, 4.0), (1.0, 2.0, 3.5)))
    n = int(some["decided_by"][1:].split()[0])
    # Welch 95% half-width h at 3 seeds, distance d: 3 x (2.8 / 1.96 x h / d)^2
    half = (some["ci_high"] - some["ci_low"]) / 2
    assert n == int(np.ceil(3 * (2.8 / 1.96 * half / abs(some["ours"])) ** 2)) and n == some["seeds_to_decide"]


def test_one_seed_out_names_the_seeds_a_verdict_rests_on():
    claim = claim_of("less", "advice_total")
    apart = judge(claim, pair((10, 11, 12, 13, 14), (50, 51, 52, 53, 54)))  # 4 against 5: p = 1/126 each way
    assert apart["verdict"] == "reproduced" and apart["one_seed_out"] == "holds"
    # without td3's 17 the spread of (12.5, 15, 16, 18) widens Welch's interval past 0: t(0.975, 5.2) x 1.344 =
    # 3.43 > the difference 15.375 - 12 = 3.375; without the 18 it still clears it (2.94 < 3.125)
    close = judge(claim, pair((10, 11, 12, 13, 14), (12.5, 15, 16, 17, 18)))
    assert close["verdict"] == "reproduced" and close["one_seed_out"] == "falls without td3 seed 3"
    assert judge(claim, pair((10, 11, 12), (50, 51, 52, 53, 54)))["one_seed_out"] == "untestable at 3 seeds"
    assert judge(claim, pair((10, 11, 12, 13, 14), (12, 11, 10, 13, 14)))["one_seed_out"] == ""  # undecided
    value = claim_of("value", "advice_total", paper_value=100, tolerance=0.25)  # only the method's seeds count
    assert judge(value, pair((100, 101, 99, 100), (0, 0, 0)))["one_seed_out"] == "holds"
    assert judge(value, pair((100, 101, 99), (0, 0, 0, 0)))["one_seed_out"] == "untestable at 3 seeds"


def test_every_row_has_the_same_columns_and_is_deterministic():
    claims = [claim_of("value", "advice_total", paper_value=2.0, tolerance=0.1, source="Fig. 9", text="t"),
              claim_of("less", "advice_total", id="l"), claim_of("more", "success_rate", id="m"),
              claim_of("close", "final_score", id="c", tolerance=1.0), claim_of("less", "convergence", id="v"),
              claim_of("less", "advice_total", task="pendulum", id="p")]
    spread = metrics((1, 5, 2), (3, 1, 4), qdp_success=(0.1, 0.5, 0.2), td3_success=(0.3, 0.1, 0.4))
    spread["final_score_train"], spread["final_score_last3"] = 0.4, 0.5
    for claim in claims[:-1]:
        row = judge(claim, spread, reps=300)
        assert set(row) == ROW and pd.Series(row).equals(pd.Series(judge(claim, spread, reps=300, seed=0))), claim["id"]
        assert {k: row[k] for k in ("id", "task", "source", "kind", "metric", "text")} == {
            k: claim[k] for k in ("id", "task", "source", "kind", "metric", "text")}
    table = judge_all(claims, spread, ["lunarlander"], 300, 7, {"lunarlander": 250})
    assert set(table.columns) == ROW | {"q_value"} and table.iloc[-1]["verdict"] == "not run in this profile"
    expected = judge(claims[1], spread, 300, 7, 250)
    got = table.iloc[1].to_dict()
    assert pd.Series(got).drop(["paper_value", "q_value"]).equals(pd.Series(expected).drop("paper_value"))
