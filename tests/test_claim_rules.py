"""The verdict rules of claims.csv on hand-made per-seed metrics: permutation and Gehan tests for less/more,
equivalence tests for value/close, the readings of each metric, remedies, leanings and the break-even p; then one
reading's verdict (judge_reading) branch by branch, on per-seed values whose intervals and p-values are worked out
here: censored and uncensored `value` claims, `close` claims, floors, too few seeds, the median's coarse test."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy.stats import t as scipy_t
from test_claims import ROW, claim_of, metrics, pair

from qdp.study import verdicts
from qdp.study.claims import (
    LACK,
    MIN_SEEDS,
    POWER,
    SEED_CAP,
    break_even_p,
    decided_by,
    judge,
    judge_all,
    judge_reading,
    readings,
)


def test_first_crossing_and_staying_above_are_two_readings_of_convergence():
    from qdp.study.stats import convergence_episode, first_crossing

    returns = np.array([0, 60, 70, 10, 0, 80, 90, 95], float)  # window 1: above 50 at 2-3, dips, above from 6
    assert first_crossing(returns, 50, 1) == 2.0 and convergence_episode(returns, 50, 1) == 6.0
    assert np.isnan(first_crossing(np.zeros(5), 50, 1)) and np.isnan(convergence_episode(np.zeros(5), 50, 1))
    assert first_crossing(returns, 50, 2) == 3.0  # moving averages 0, 30, 65, ...


def test_convergence_counts_full_windows_only():
    from qdp.study.stats import convergence_episode, first_crossing

    # one lucky first episode: the average of what exists (100 after episode 1, 52.5 after 2) is above 50, but no
    # full 4-episode window is until episode 7 (averages 27.5, 7.5, 30, 53.75 from episode 4)
    returns = np.array([100, 5, 5, 0, 20, 95, 100, 100], float)
    assert first_crossing(returns, 50, 4) == 7.0 and convergence_episode(returns, 50, 4) == 7.0
    assert np.isnan(first_crossing(np.full(3, 100.0), 50, 4))  # shorter than one window: never measured above
    assert first_crossing(np.full(4, 100.0), 50, 4) == 4.0 == convergence_episode(np.full(4, 100.0), 50, 4)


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
    family = {"q_value", "q_against", "headline"}
    assert set(table.columns) == ROW | family and table.iloc[-1]["verdict"] == "not run in this profile"
    expected = judge(claims[1], spread, 300, 7, 250)
    got = table.iloc[1].to_dict()
    assert pd.Series(got).drop(["paper_value", *family]).equals(pd.Series(expected).drop("paper_value"))


T95_2 = 2.919986  # t(0.95, 2 dof): the 90% interval of three seeds


def _part(column, mine, versus=(), episodes=300, **other_columns):
    """Per-seed values of `column` for qdp-hrl (`mine`) and td3 (`versus`), with each seed's episode count."""
    rows = [{"method": method, "seed": seed, column: value, "episodes": episodes, "steps": 100 * episodes}
            for method, values in (("qdp-hrl", mine), ("td3", versus)) for seed, value in enumerate(values)]
    table = pd.DataFrame(rows)
    for name, values in other_columns.items():
        table[name] = values
    return table


def value_claim(paper_value, tolerance, metric="convergence_first"):
    return {"kind": "value", "method": "qdp-hrl", "metric": metric, "paper_value": paper_value,
            "tolerance": tolerance}


def seeds_for(seeds, half, distance):
    return max(seeds, math.ceil(seeds * (POWER * half / distance) ** 2))


def test_a_value_claim_inside_its_margin_counts_seeds_from_the_nearer_end():
    # 45, 50, 55 against 50 +- 10%: mean 50 on the margin's centre, sd 5, interval 50 +- 8.43 leaves it: open
    row = judge_reading(value_claim(50, 0.1), _part("convergence_first", (45.0, 50.0, 55.0)), "convergence_first",
                        "mean")
    half = T95_2 * 5 / math.sqrt(3)
    assert row["verdict"] == LACK and row["leans"] == "reproduced" and row["censored"] == 0 and row["level"] == 0.90
    assert (row["ours"], row["ci_low"], row["ci_high"]) == (50.0, pytest.approx(50 - half), pytest.approx(50 + half))
    assert row["seeds_to_decide"] == seeds_for(3, half, 5.0)  # 5 episodes to either end of [45, 55]


def test_a_value_claim_outside_its_margin_counts_seeds_from_the_farther_end():
    # 50, 60, 70: mean 60, 5 beyond the upper end 55 and 15 beyond the lower end 45; sd 10: open
    row = judge_reading(value_claim(50, 0.1), _part("convergence_first", (50.0, 60.0, 70.0)), "convergence_first",
                        "mean")
    half = T95_2 * 10 / math.sqrt(3)
    assert row["verdict"] == LACK and row["leans"] == "not"
    assert row["seeds_to_decide"] == seeds_for(3, half, 5.0)


def test_a_mean_on_either_end_of_the_margin_leans_reproduced():
    for values in ((44.0, 45.0, 46.0), (54.0, 55.0, 56.0)):  # means 45 and 55: the margin's ends
        assert judge_reading(value_claim(50, 0.1), _part("convergence_first", values), "convergence_first",
                             "mean")["leans"] == "reproduced"


def test_a_censored_value_claim_can_only_be_late():
    claim = value_claim(50, 0.1)
    # one seed never crossed (censored at its 60 episodes), two at 60: the bounds' mean 60 sits past the upper end
    # 55 with no spread, so the interval [60, 60] lies beyond it: later than the paper, whatever the censored seed
    late = judge_reading(claim, _part("convergence_first", (np.nan, 60.0, 60.0), episodes=60), "convergence_first",
                         "mean")
    assert (late["verdict"], late["leans"], late["censored"]) == ("not reproduced", "not", 1)
    # bounds exactly at the upper end: not beyond it, and the censored seed may lie anywhere above: no lean
    edge = judge_reading(claim, _part("convergence_first", (np.nan, 55.0, 55.0), episodes=55), "convergence_first",
                         "mean")
    assert (edge["verdict"], edge["leans"], edge["ours"]) == (LACK, "", 55.0)
    # bounds inside the margin: a censored seed still leaves only "later" provable: undecided, no lean
    early = judge_reading(claim, _part("convergence_first", (np.nan, 48.0, 50.0), episodes=52), "convergence_first",
                          "mean")
    assert (early["verdict"], early["leans"]) == (LACK, "")
    assert math.isnan(early["seeds_to_decide"])  # a budget, not seeds, decides it


def test_fewer_than_min_seeds_give_no_numbers_at_all():
    assert MIN_SEEDS == 3
    few = judge_reading(value_claim(50, 0.1), _part("convergence_first", (50.0, 51.0)), "convergence_first", "mean")
    assert few["verdict"] == LACK and few["seeds"] == 2 and math.isnan(few["ours"]) and math.isnan(few["level"])
    assert few["leans"] == "" and few["censored"] == 0  # nothing measured: no side to lean to
    claim = {"kind": "more", "method": "qdp-hrl", "versus": "td3", "metric": "final_score"}
    pair = judge_reading(claim, _part("final_score", (0.9, 0.8), (0.1, 0.2)), "final_score", "mean")
    assert pair["verdict"] == LACK and pair["seeds"] == 2 and math.isnan(pair["ours"])
    assert math.isnan(pair["p_value"])
    # three seeds each, but td3's values unknown (no evaluations): nothing to test
    unknown = judge_reading(claim, _part("final_score", (0.9, 0.8, 0.7), (np.nan,) * 3), "final_score", "mean")
    assert unknown["verdict"] == LACK and math.isnan(unknown["p_value"]) and math.isnan(unknown["ours"])


def test_a_close_claim_at_exactly_its_tolerance_is_reproduced():
    claim = {"kind": "close", "method": "qdp-hrl", "versus": "td3", "metric": "final_score", "tolerance": 1.0}
    # no spread: the difference td3 - qdp-hrl is -1 exactly, its interval [-1, -1] inside [-1, 1] (closed)
    row = judge_reading(claim, _part("final_score", (11.0, 11.0, 11.0), (10.0, 10.0, 10.0)), "final_score", "mean")
    assert (row["verdict"], row["leans"], row["ours"], row["level"]) == ("reproduced", "reproduced", -1.0, 0.90)
    assert math.isnan(row["seeds_to_decide"])  # decided: no remedy
    far = judge_reading(claim, _part("final_score", (13.0, 11.0, 12.0), (10.0, 10.0, 10.0)), "final_score", "mean")
    # difference -2, Welch interval with td3's variance 0: -2 +- t(0.95, 2) x 1 / sqrt(3) = [-3.69, -0.31]: open
    half = T95_2 / math.sqrt(3)
    assert (far["verdict"], far["leans"]) == (LACK, "not")
    assert (far["ci_low"], far["ci_high"]) == (pytest.approx(-2 - half), pytest.approx(-2 + half))
    assert far["seeds_to_decide"] == seeds_for(3, half, 1.0)  # |tolerance - |difference|| = 1


def test_a_success_rate_at_its_floor_everywhere_compares_nothing():
    claim = {"kind": "more", "method": "qdp-hrl", "versus": "td3", "metric": "success_rate"}
    row = judge_reading(claim, _part("success_rate", (0.0,) * 3, (0.0,) * 3), "success_rate", "median")
    assert row["verdict"] == LACK and row["off_floor"] == 0 and math.isnan(row["p_value"])
    assert (row["ours"], row["ci_low"], row["ci_high"], row["level"]) == (0.0, 0.0, 0.0, 0.95)
    # one seed off the floor: that is a comparison (mean reading: +0.1 / 3)
    one = judge_reading(claim, _part("success_rate", (0.0, 0.0, 0.1), (0.0,) * 3), "success_rate", "mean")
    assert one["off_floor"] == 1 and one["ours"] == pytest.approx(0.1 / 3) and one["p_value"] == pytest.approx(0.5)


def test_the_median_reading_needs_its_own_test_in_both_directions():
    # qdp-hrl 0, 0, 0 against td3 1, 1, 1 on "more": every bootstrap median difference is -1 (interval [-1, -1]),
    # but the median's permutation test ties: splits with two of the 1s on a side also give medians 1 and 0, so
    # P(median difference >= 1) = (3 x 3 + 1) / 20 = 0.5 and "less" is not shown either: undecided, leaning not
    claim = {"kind": "more", "method": "qdp-hrl", "versus": "td3", "metric": "success_rate"}
    low = judge_reading(claim, _part("success_rate", (0.0,) * 3, (1.0,) * 3), "success_rate", "median")
    assert (low["verdict"], low["leans"], low["ours"], low["ci_high"]) == (LACK, "not", -1.0, -1.0)
    high = judge_reading(claim, _part("success_rate", (1.0,) * 3, (0.0,) * 3), "success_rate", "median")
    assert (high["verdict"], high["leans"], high["p_value"]) == (LACK, "reproduced", 0.5)
    # the mean's test separates them: 1 / 20
    mean = judge_reading(claim, _part("success_rate", (1.0,) * 3, (0.0,) * 3), "success_rate", "mean")
    assert (mean["verdict"], mean["p_value"]) == ("reproduced", pytest.approx(0.05))


def test_a_difference_below_one_still_leans_and_a_shown_negative_one_is_not_reproduced():
    claim = {"kind": "more", "method": "qdp-hrl", "versus": "td3", "metric": "final_score"}
    small = judge_reading(claim, _part("final_score", (0.5, 0.6, 0.7), (0.45, 0.5, 0.65)), "final_score", "mean")
    assert small["ours"] == pytest.approx(0.2 / 3) and small["leans"] == "reproduced" and small["verdict"] == LACK
    worse = judge_reading(claim, _part("final_score", (0.1, 0.2, 0.3), (2.1, 2.2, 2.3)), "final_score", "mean")
    assert worse["verdict"] == "not reproduced" and worse["ci_high"] < 0 and worse["p_value"] == 1.0
    assert math.isnan(worse["seeds_to_decide"])  # decided: no seeds to ask for
    # fully separated (the exact test's 1/20 the other way) but spread: Welch's interval reaches past 0, below 1
    wide = judge_reading(claim, _part("final_score", (0.0, 1.0, 2.0), (2.1, 3.0, 4.0)), "final_score", "mean")
    assert wide["verdict"] == LACK and wide["leans"] == "not" and 0 < wide["ci_high"] < 1


def test_the_seed_reaches_every_test_and_interval():
    # ten seeds a side: C(20, 10) relabellings are sampled, so the p-value depends on the seed given
    rng = np.random.default_rng(0)
    mine, versus = rng.normal(0.6, 0.2, 10), rng.normal(0.5, 0.2, 10)
    claim = {"kind": "more", "method": "qdp-hrl", "versus": "td3", "metric": "final_score"}
    row = judge_reading(claim, _part("final_score", mine, versus), "final_score", "mean", seed=3)
    assert row["p_value"] == verdicts.permutation_p(mine, versus, "mean", 3)
    censored = {"kind": "less", "method": "qdp-hrl", "versus": "td3", "metric": "convergence_first"}
    rows = _part("convergence_first", mine * 100, versus * 100 + 20)
    got = judge_reading(censored, rows, "convergence_first", "mean", seed=3)
    assert got["p_value"] == verdicts.gehan_p(versus * 100 + 20, [True] * 10, mine * 100, [True] * 10, 3)
    # the median's bootstrap interval too
    a = judge_reading(claim, _part("final_score", mine, versus), "final_score", "median", reps=500, seed=3)
    b = judge_reading(claim, _part("final_score", mine, versus), "final_score", "median", reps=500, seed=4)
    again = judge_reading(claim, _part("final_score", mine, versus), "final_score", "median", reps=500, seed=3)
    assert a["ci_low"] != b["ci_low"] and (a["ci_low"], a["ci_high"]) == (again["ci_low"], again["ci_high"])


def test_remedies_in_words():
    assert decided_by({"verdict": "reproduced"}, np.array([300]), None) == ""
    assert decided_by({"verdict": LACK, "seeds": 2}, np.array([300]), None) == f"≥ {MIN_SEEDS} seeds"
    # a row without a seed count was judged on enough of them; one without seeds_to_decide names no number
    assert decided_by({"verdict": LACK, "ours": 1.0}, np.array([300]), None) == f"≥ {MIN_SEEDS} seeds"
    assert decided_by({"verdict": LACK, "ours": 1.0, "seeds_to_decide": 40.0}, np.array([300]), None) == "~40 seeds"
    # off the floor on fewer seeds than a test needs: budget, not seeds; on MIN_SEEDS seeds: seeds
    floor = {"verdict": LACK, "ours": 0.1, "seeds": 3, "seeds_to_decide": 12.0}
    assert decided_by(floor | {"off_floor": MIN_SEEDS - 1}, np.array([300]), None) == "a longer budget"
    assert decided_by(floor | {"off_floor": MIN_SEEDS}, np.array([300]), None) == "~12 seeds"
    assert decided_by(floor | {"off_floor": np.nan}, np.array([300]), None) == "~12 seeds"
    assert decided_by(floor | {"seeds_to_decide": float(SEED_CAP)}, np.array([300]), None) == f"~{SEED_CAP} seeds"
    assert decided_by(floor | {"seeds_to_decide": SEED_CAP + 1.0}, np.array([300]), None).startswith("> 1000")
    assert decided_by({"verdict": LACK, "censored": 1}, np.array([300, 400]), 350) == "a longer budget"
    assert decided_by({"verdict": LACK, "censored": 1}, np.array([350, 400]), 350) == \
        "undecidable at the paper's budget"


def test_the_break_even_p_reads_phrls_own_gate_open_steps():
    claim = {"kind": "less", "method": "qdp-hrl", "versus": "phrl", "metric": "advice_total"}
    table = pd.DataFrame({"method": ["qdp-hrl", "qdp-hrl", "phrl", "phrl", "td3"],
                          "advice_total": [10, 20, 90, 110, 0], "monitoring_steps": [1000, 1000, 100, 200, 5000]})
    assert break_even_p(claim, table) == pytest.approx(15 / 150)
    # PHRL watched less than one step on average: still a rate
    small = table.assign(monitoring_steps=[1000, 1000, 1, 0, 5000])
    assert break_even_p(claim, small) == pytest.approx(15 / 0.5)
    assert math.isnan(break_even_p(claim, table.assign(monitoring_steps=[1000, 1000, 0, 0, 5000])))


def test_single_readings_are_named_in_words_and_value_claims_drop_the_steps_reading():
    advice = readings({"kind": "less", "metric": "advice_total"})
    assert advice == (("advice over the run, mean over seeds", "advice_total", "mean"),)
    assert readings({"kind": "value", "metric": "last_advice"}) == (
        ("last advised episode, mean", "last_advice", "mean"),)
    assert readings({"kind": "less", "metric": "monitoring_steps"}) == (
        ("monitoring_steps", "monitoring_steps", "mean"),)
    value = [column for _, column, _ in readings({"kind": "value", "metric": "convergence"})]
    assert "convergence_first_steps" not in value and value[0] == "convergence_first"
    success = readings({"kind": "value", "metric": "success_rate"})
    assert [statistic for _, _, statistic in success] == ["mean"]  # equivalence tests compare means


def test_the_seed_and_the_reps_reach_every_test_and_interval(monkeypatch):
    from qdp.study import claims as claims_module

    seen = []
    permutation, gehan, difference = verdicts.permutation_p, verdicts.gehan_p, claims_module._difference_ci
    monkeypatch.setattr(verdicts, "permutation_p", lambda a, b, statistic="mean", seed=0:
                        seen.append(("permutation", seed)) or permutation(a, b, statistic, seed))
    monkeypatch.setattr(verdicts, "gehan_p", lambda a, a_seen, b, b_seen, seed=0:
                        seen.append(("gehan", seed)) or gehan(a, a_seen, b, b_seen, seed))
    monkeypatch.setattr(claims_module, "_difference_ci", lambda a, b, statistic, reps, seed:
                        seen.append(("interval", reps, seed)) or difference(a, b, statistic, reps, seed))
    spread = metrics((1, 5, 2), (3, 1, 4), qdp_success=(0.1, 0.5, 0.2), td3_success=(0.3, 0.1, 0.4))
    judge_all([claim_of("more", "success_rate"), claim_of("less", "convergence")], spread, ["lunarlander"], 123, 7)
    # a decided verdict is judged again without each seed (one_seed_out): those judgements get the seed too
    decided = judge_all([claim_of("less", "advice_total")], pair((10, 11, 12, 13, 14), (50, 51, 52, 53, 54)),
                        ["lunarlander"], 123, 7)
    assert decided["one_seed_out"].item() == "holds"
    assert {kind for kind, *_ in seen} == {"permutation", "gehan", "interval"} and len(seen) > 20
    assert {entry[-1] for entry in seen} == {7} and {entry[1] for entry in seen if entry[0] == "interval"} == {123}


def test_the_papers_budget_and_both_methods_episodes_decide_what_a_budget_can_do():
    # qdp-hrl still advised on one seed, td3 on two: undecided, censored. td3 ran 200 episodes, qdp-hrl 300
    table = pair((np.nan, 40, 42), (np.nan, np.nan, 30), "last_advice")
    table.loc[table["method"] == "td3", "episodes"] = 200
    claim = claim_of("less", "last_advice")
    at = judge_all([claim], table, ["lunarlander"], 200, 0, {"lunarlander": 200})
    assert at["verdict"].item() == LACK and at["decided_by"].item() == "undecidable at the paper's budget"
    # the paper's figures span 250 episodes: td3's 200 fall short of them, so a longer budget could still decide it
    short = judge_all([claim], table, ["lunarlander"], 200, 0, {"lunarlander": 250})
    assert short["decided_by"].item() == "a longer budget"
    assert judge_all([claim], table, ["lunarlander"], 200, 0)["decided_by"].item() == "a longer budget"


def test_a_claim_on_one_method_is_judged_where_that_method_ran_and_others_say_they_did_not_run():
    value = {k: v for k, v in claim_of("value", "advice_total", paper_value=11, tolerance=0.5).items()
             if k != "versus"}
    without_td3 = metrics((1, 5, 2), (3, 1, 4)).query("method != 'td3'")
    table = judge_all([value, claim_of("less", "advice_total", id="d")], without_td3, ["lunarlander"], 100, 0)
    assert table.iloc[0]["verdict"] == "reproduced" and table.iloc[0]["seeds"] == 3
    missing = table.iloc[1]
    assert (missing["id"], missing["task"], missing["verdict"]) == ("d", "lunarlander", "not run in this profile")
    assert (missing["seeds"], missing["censored"]) == (0, 0)


def test_a_run_without_evaluations_is_read_off_its_training_curve_and_single_readings_give_no_why():
    table = pair((0.2, 0.3, 0.4), (0.5, 0.6, 0.7), "final_score_train")
    table["final_score"] = table["final_score_last3"] = np.nan
    table["evaluations"] = 0
    row = judge(claim_of("more", "final_score"), table)
    assert row["reading"] == "last 10% of training episodes" and row["other_readings"] == ""
    assert row["why"] == ""  # one reading left: nothing to choose between
    assert judge(claim_of("less", "advice_total"), pair((1, 2, 3), (4, 5, 6)))["why"] == ""
    # a value claim on success rates keeps the mean reading alone: no why either
    success = judge(claim_of("value", "success_rate", paper_value=0.5, tolerance=0.5),
                    pair((0.4, 0.5, 0.6), (0.0, 0.0, 0.0), "success_rate"))
    assert success["reading"] == "mean over seeds" and success["why"] == ""


def test_one_seed_out_checks_a_not_reproduced_verdict_too_and_lists_every_seed_it_rests_on():
    claim = claim_of("less", "advice_total")
    wrong = judge(claim, pair((50, 51, 52, 53, 54), (10, 11, 12, 13, 14)), reps=100)
    assert wrong["verdict"] == "not reproduced" and wrong["one_seed_out"] == "holds"
    two = judge(claim, pair((10, 11, 12, 13, 14), (12.5, 14.5, 16, 17, 18)), reps=100)
    assert two["verdict"] == "reproduced" and two["one_seed_out"] == "falls without td3 seed 2, td3 seed 3"


def test_a_row_without_numbers_asks_for_budget_and_an_unknown_distance_for_no_seed_count():
    from qdp.study.claims import _seeds_needed

    assert decided_by({"verdict": LACK, "seeds": 3}, np.array([300]), None) == "a longer budget"  # nothing measured
    assert np.isnan(_seeds_needed(3, 1.0, np.nan)) and np.isnan(_seeds_needed(3, np.nan, 1.0))
    assert _seeds_needed(3, 1.0, 0.0) == np.inf and _seeds_needed(3, 0.1, 10.0) == 3.0


def test_a_value_claims_seed_count_is_measured_to_the_nearer_end_of_its_margin_on_either_side():
    # 45, 47, 49 against 50 +- 10%: mean 47, 2 from the lower end 45 and 8 from the upper; 51, 53, 55 the mirror
    half = T95_2 * 2 / math.sqrt(3)
    for values in ((45.0, 47.0, 49.0), (51.0, 53.0, 55.0)):
        row = judge_reading(value_claim(50, 0.1), _part("convergence_first", values), "convergence_first", "mean")
        assert row["verdict"] == LACK and row["leans"] == "reproduced"
        assert row["seeds_to_decide"] == seeds_for(3, half, 2.0), values


def test_the_median_interval_is_a_percentile_bootstrap_within_each_side():
    from qdp.study.claims import _difference_ci

    # each side's seeds resampled on their own; the 2.5th and 97.5th percentiles of the differences of medians
    a, b = np.array([0.3, 1.1, 1.7, 2.2, 2.9, 3.4]), np.array([0.1, 0.4, 0.9, 1.6, 2.8, 3.3])
    diff, low, high = _difference_ci(a, b, "median", reps=400, seed=3)
    rng = np.random.default_rng(3)
    diffs = np.median(rng.choice(a, (400, 6)), 1) - np.median(rng.choice(b, (400, 6)), 1)
    assert (diff, low, high) == (pytest.approx(1.95 - 1.25), *np.percentile(diffs, [2.5, 97.5]))
    # a constant side adds no width, but the other side's resamples still do
    _, low, high = _difference_ci(np.ones(4), b[:4], "median", reps=400, seed=3)
    assert low < high


def test_common_horizon_by_hand():
    from qdp.study.claims import common_horizon

    # budgets 300, 250 | 400, 500: horizon 250. a: 40 seen, never (censored at 250); b: 260 seen (beyond 250: now
    # censored), 100 seen
    a, a_seen, b, b_seen = common_horizon(np.array([40.0, 250.0]), np.array([True, False]), np.array([300.0, 250.0]),
                                          np.array([260.0, 100.0]), np.array([True, True]), np.array([400.0, 500.0]))
    np.testing.assert_array_equal(a, [40, 250])
    np.testing.assert_array_equal(a_seen, [True, False])
    np.testing.assert_array_equal(b, [250, 100])
    np.testing.assert_array_equal(b_seen, [False, True])


def test_a_convergence_comparison_is_judged_over_the_horizon_both_methods_were_watched():
    # qdp-hrl ran 100 episodes a seed and crossed at 30-50; td3 ran 400 and crossed at 150-350, which qdp-hrl's
    # seeds could never have shown: over the common 100 episodes td3 is censored at 100 (beyond every qdp-hrl seed)
    table = pair((30, 40, 50), (150, 250, 350), "convergence_first").query("task == 'lunarlander'")
    table.loc[table["method"] == "qdp-hrl", "episodes"] = 100
    table.loc[table["method"] == "td3", "episodes"] = 400
    row = judge_reading(claim_of("less", "convergence_first"), table, "convergence_first", "mean")
    assert row["censored"] == 3 and row["verdict"] == "reproduced"
    assert row["p_value"] == verdicts.gehan_p([100] * 3, [False] * 3, [30, 40, 50], [True] * 3)
    assert row["ours"] == pytest.approx(100 - 40)  # the difference over the horizon: bounds, not the unseen values
    # a qdp-hrl seed that never crossed within its 100 episodes: its order against td3's (all beyond 100) is unknown
    table.loc[(table["method"] == "qdp-hrl") & (table["seed"] == 2), "convergence_first"] = np.nan
    row = judge_reading(claim_of("less", "convergence_first"), table, "convergence_first", "mean")
    assert row["censored"] == 4 and row["p_value"] == verdicts.gehan_p([100] * 3, [False] * 3, [30, 40, 100],
                                                                        [True, True, False])


def test_a_claim_about_the_end_of_training_on_an_early_phase_budget_is_measured_not_judged():
    from qdp.study.claims import EARLY

    decided = metrics((40, 41, 42), (80, 81, 82))  # qdp-hrl crosses first on every seed, 30000 steps a seed
    claims = [claim_of("less", "convergence", id="conv"), claim_of("less", "advice_total", versus="phrl", id="adv")]
    over = judge_all(claims, decided, ["lunarlander"], 100, 0, paper_steps={"lunarlander": 119_999})  # > a quarter
    assert list(over["verdict"]) == ["reproduced", "reproduced"]
    early = judge_all(claims, decided, ["lunarlander"], 100, 0, paper_steps={"lunarlander": 120_000})  # a quarter
    conv, adv = early.iloc[0], early.iloc[1]
    assert conv["verdict"] == EARLY == conv["headline"] and np.isnan(conv["q_value"]) and conv["ours"] == 40
    assert "early phase" in conv["other_readings"] and "reproduced" not in conv["other_readings"]
    assert conv["decided_by"] == "runs of more than 25% of the paper's length (30,000 env steps)"
    assert adv["verdict"] == "reproduced"  # suggestion counts are not about the end of training
    assert adv["q_value"] == pytest.approx(adv["p_value"])  # a family of one: the early-phase row is not in it


def test_the_headline_counts_a_verdict_only_under_the_false_discovery_rule():
    from qdp.study.claims import NOMINAL_ONLY, headline

    assert headline("reproduced", 0.05, np.nan) == "reproduced"
    assert headline("reproduced", 0.056, 0.9) == NOMINAL_ONLY
    assert headline("not reproduced", 0.01, 0.04) == "not reproduced"
    assert headline("not reproduced", 0.01, 0.2) == NOMINAL_ONLY
    assert headline(LACK, 0.01, 0.01) == LACK
    # one claim at p = 1/20 among nine with p = 1: alone it is reproduced, in the family its q is 10 x 1/20
    decided = metrics((40, 41, 42), (80, 81, 82))
    claims = [claim_of("less", "convergence", id="conv")] + [  # "PHRL asks less than QDP-HRL": p = 1
        claim_of("less", "advice_total", id=f"x{i}", method="phrl", versus="qdp-hrl") for i in range(9)]
    table = judge_all(claims, decided, ["lunarlander"], 100, 0)
    first = table.iloc[0]
    assert first["verdict"] == "reproduced" and first["p_value"] == pytest.approx(1 / 20)
    assert first["q_value"] == pytest.approx(0.5) and first["headline"] == NOMINAL_ONLY


def test_equivalence_claims_carry_p_values_that_agree_with_their_intervals():
    # value claim: paper 100 +- 20%; seeds 100, 101, 99 (inside); close claim likewise: both reproduced with p <= 0.05
    value = claim_of("value", "convergence", paper_value=100, tolerance=0.2)
    row = judge_reading(value, metrics((100, 101, 99), (1, 1, 1)), "convergence", "mean")
    assert row["verdict"] == "reproduced" and row["p_value"] <= 0.05 and row["p_against"] > 0.5
    late = judge_reading(value, metrics((200, 201, 199), (1, 1, 1)), "convergence", "mean")
    assert late["verdict"] == "not reproduced" and late["p_against"] <= 0.05 and late["p_value"] > 0.5
    close = claim_of("close", "final_return", tolerance=5.0)
    both = pair((10, 11, 12), (10.5, 11, 11.5), "final_return").query("task == 'lunarlander'")
    row = judge_reading(close, both, "final_return", "mean")
    assert row["verdict"] == "reproduced" and row["p_value"] <= 0.05
    mean, se, dof = verdicts.welch_parts([10.5, 11, 11.5], [10, 11, 12])
    assert row["p_value"] == pytest.approx(max(scipy_t.sf((mean + 5) / se, dof), scipy_t.sf((5 - mean) / se, dof)))
