"""Claim verdicts and human cost on hand-made per-seed metrics."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from qdp.study.claims import human_cost, judge, load_claims

CLAIMS = Path(__file__).resolve().parent.parent / "analysis" / "reference" / "paper_claims.yaml"


def metrics(qdp_conv, td3_conv, qdp_advice=(10, 12, 11), phrl_advice=(50, 55, 60), episodes=300,
            qdp_success=(0.5, 0.5, 0.5), td3_success=(0.2, 0.2, 0.2)):
    rows = []
    for method, conv, advice, success in (("qdp-hrl", qdp_conv, qdp_advice, qdp_success),
                                          ("td3", td3_conv, (0, 0, 0), td3_success),
                                          ("phrl", td3_conv, phrl_advice, td3_success)):
        for seed, (c, a, r) in enumerate(zip(conv, advice, success)):
            rows.append({"task": "lunarlander", "method": method, "seed": seed, "convergence": c,
                         "advice_total": a, "queries_total": 2 * a, "last_advice": 5 if a else 0,
                         "monitoring_steps": 100,
                         "final_return": 100.0 + a, "final_score": 0.5, "success_rate": r,
                         "episodes": episodes})
    return pd.DataFrame(rows)


def claim_of(kind, metric, **extra):
    return {"id": "c", "task": "lunarlander", "source": "", "kind": kind, "metric": metric, "method": "qdp-hrl",
            "versus": "td3", "text": ""} | extra


def test_censored_value_claim_is_decided_only_when_even_the_bound_is_too_late():
    claim = claim_of("value", "convergence", paper_value=120, tolerance=0.25)
    never = np.nan, np.nan, np.nan
    late = judge(claim, metrics(never, (1, 1, 1), episodes=400))  # bound 400 > 120 + 30
    assert late["verdict"] == "not reproduced" and late["censored"] == 3 and late["ours"] == 400
    assert judge(claim, metrics(never, (1, 1, 1), episodes=140))["verdict"].startswith("not enough")  # 140 < 150
    mixed = judge(claim, metrics((300, np.nan, 350), (1, 1, 1), episodes=400))  # bounds 300, 400, 350
    assert mixed["verdict"] == "not reproduced" and mixed["censored"] == 1 and mixed["ci_low"] >= 300
    early = judge(claim, metrics((100, np.nan, 110), (1, 1, 1), episodes=400))  # one seed late, two on time
    assert early["verdict"].startswith("not enough")


def test_censored_versus_can_show_faster_and_censored_method_can_show_slower():
    claim = claim_of("less", "convergence")
    faster = judge(claim, metrics((110, 125, 130), (np.nan, np.nan, np.nan), episodes=300))
    assert faster["verdict"] == "reproduced" and faster["censored"] == 3
    assert faster["ours"] == 300 - (110 + 125 + 130) / 3
    slower = judge(claim, metrics((np.nan, np.nan, np.nan), (250, 240, 260), episodes=300))
    assert slower["verdict"] == "not reproduced" and slower["ours"] == 250 - 300
    # the bound of a censored TD3 seed lies below QDP-HRL's values: no "slower" verdict from a bound
    cut = judge(claim, metrics((200, 210, 220), (100, np.nan, 120), episodes=150))
    assert cut["ci_high"] < 0 and cut["verdict"].startswith("not enough")
    both = judge(claim, metrics((np.nan, 1, 1), (np.nan, 1, 1)))
    assert both["verdict"].startswith("not enough")


def test_more_claim_and_factor_of_a_less_claim():
    more = claim_of("more", "success_rate")
    assert judge(more, metrics((1, 1, 1), (1, 1, 1)))["verdict"] == "reproduced"
    assert judge(more, metrics((1, 1, 1), (1, 1, 1), qdp_success=(0.1, 0.1, 0.15)))["verdict"] == "not reproduced"
    half = claim_of("less", "advice_total", versus="phrl", factor=0.5)
    assert judge(half, metrics((1, 1, 1), (1, 1, 1), qdp_advice=(20, 22, 24)))["verdict"] == "reproduced"  # < 27.5
    assert judge(half, metrics((1, 1, 1), (1, 1, 1), qdp_advice=(35, 36, 37)))["verdict"] == "not reproduced"


def test_relative_close_claim():
    claim = claim_of("close", "advice_total", versus="phrl", tolerance=0.1, relative=True)  # phrl mean 55: +-5.5
    assert judge(claim, metrics((1, 1, 1), (1, 1, 1), qdp_advice=(54, 55, 56)))["verdict"] == "reproduced"
    assert judge(claim, metrics((1, 1, 1), (1, 1, 1), qdp_advice=(10, 12, 11)))["verdict"] == "not reproduced"


def test_value_claim_reproduced_and_not():
    claim = {"id": "x", "task": "lunarlander", "source": "Fig. 8", "kind": "value", "metric": "convergence",
             "method": "qdp-hrl", "paper_value": 120, "tolerance": 0.25, "text": ""}
    assert judge(claim, metrics((110, 125, 130), (250, 250, 250)))["verdict"] == "reproduced"
    assert judge(claim, metrics((400, 420, 410), (250, 250, 250)))["verdict"] == "not reproduced"
    assert judge(claim, metrics((110, np.nan, 130), (250, 250, 250)))["verdict"].startswith("not enough")


def test_less_claim_uses_the_interval():
    claim = {"id": "y", "task": "lunarlander", "source": "", "kind": "less", "metric": "advice_total",
             "method": "qdp-hrl", "versus": "phrl", "text": ""}
    assert judge(claim, metrics((1, 1, 1), (1, 1, 1)))["verdict"] == "reproduced"
    reverse = judge(claim, metrics((1, 1, 1), (1, 1, 1), qdp_advice=(90, 95, 99)))
    assert reverse["verdict"] == "not reproduced" and reverse["ours"] < 0
    mixed = judge(claim, metrics((1, 1, 1), (1, 1, 1), qdp_advice=(10, 80, 50), phrl_advice=(60, 20, 50)))
    assert mixed["verdict"].startswith("not enough")


def test_claims_file_is_well_formed():
    claims = load_claims(CLAIMS)
    assert {c["kind"] for c in claims} == {"value", "less", "more", "close"}
    assert any(c["id"] == "lunar_conv_qdp" and c["paper_value"] == 120 for c in claims)
    assert len({c["id"] for c in claims}) == len(claims)
    # every figure of the paper's results has a claim on its task (issue 15 item 4)
    figures = {"pendulum": (4, 5, 6), "lunarlander": (8, 9, 10), "bipedal_hardcore": (13, 14), "walker2d": (16, 17, 18)}
    for task, numbers in figures.items():
        assert {f"Fig. {n}" for n in numbers} <= {c["source"] for c in claims if c["task"] == task}, task


def test_human_cost_gain_per_advice():
    table = human_cost(metrics((1, 1, 1), (1, 1, 1)), fps={"lunarlander": 50.0}).set_index("method")
    assert table.loc["td3", "return_gain_vs_td3"] == 0 and np.isnan(table.loc["td3", "gain_per_advice"])
    assert np.isclose(table.loc["qdp-hrl", "gain_per_advice"], 11.0 / 11.0)
    assert table.loc["qdp-hrl", "prompts"] == 22  # mean queries over the seeds
    assert np.isclose(table.loc["qdp-hrl", "watch_min_at_render_rate"], 100 / 50 / 60)  # 100 steps at 50 fps


def test_two_seeds_give_no_verdict():
    claim = {"id": "y", "task": "lunarlander", "source": "", "kind": "less", "metric": "advice_total",
             "method": "qdp-hrl", "versus": "phrl", "text": ""}
    two = metrics((1, 1), (1, 1), qdp_advice=(1, 2), phrl_advice=(50, 60))
    assert judge(claim, two)["verdict"].startswith("not enough")


def test_advice_until_the_end_has_no_last_episode():
    from qdp.study.claims import per_seed_metrics

    episodes = pd.DataFrame({"method": "phrl", "seed": 0, "episode": range(1, 11), "step": range(100, 1100, 100),
                             "length": 100, "return_raw": -100.0, "advice": [1] * 10, "queries": 1,
                             "r_episode": -100.0})
    evals = pd.DataFrame({"method": ["phrl"], "seed": [0], "step": [1000], "return_raw_mean": [-100.0]})
    row = per_seed_metrics(episodes, evals, "lunarlander", 200, 150, -200, 200, 3).iloc[0]
    assert np.isnan(row["last_advice"])
    episodes["advice"] = [1, 1, 1] + [0] * 7
    assert per_seed_metrics(episodes, evals, "lunarlander", 200, 150, -200, 200, 3).iloc[0]["last_advice"] == 3


def test_value_claim_at_the_edges_of_its_tolerance():
    # all seeds equal: the interval is a point, so the verdict turns exactly at paper value +- 25%
    claim = claim_of("value", "convergence", paper_value=120, tolerance=0.25)
    assert judge(claim, metrics((150, 150, 150), (1, 1, 1)))["verdict"] == "reproduced"
    assert judge(claim, metrics((151, 151, 151), (1, 1, 1)))["verdict"] == "not reproduced"
    assert judge(claim, metrics((90, 90, 90), (1, 1, 1)))["verdict"] == "reproduced"
    assert judge(claim, metrics((89, 89, 89), (1, 1, 1)))["verdict"] == "not reproduced"


def test_close_claim_at_the_edges_of_its_tolerance():
    claim = claim_of("close", "success_rate", tolerance=0.1)  # |qdp - td3| <= 0.1; td3 at 0.2
    assert judge(claim, metrics((1, 1, 1), (1, 1, 1), qdp_success=(0.3, 0.3, 0.3)))["verdict"] == "reproduced"
    assert judge(claim, metrics((1, 1, 1), (1, 1, 1), qdp_success=(0.31, 0.31, 0.31)))["verdict"] == "not reproduced"
    wide = judge(claim, metrics((1, 1, 1), (1, 1, 1), qdp_success=(0.0, 0.2, 0.4)))  # interval straddles 0.1
    assert wide["verdict"].startswith("not enough")


def test_less_claim_with_no_difference_decides_nothing():
    claim = claim_of("less", "convergence")
    assert judge(claim, metrics((100, 100, 100), (100, 100, 100)))["verdict"].startswith("not enough")


def test_claims_of_tasks_or_methods_not_run_say_so():
    from qdp.study.claims import judge_all

    claims = [claim_of("less", "convergence"), claim_of("less", "convergence", task="walker2d"),
              claim_of("less", "convergence", versus="phrl-matched")]
    table = judge_all(claims, metrics((1, 2, 3), (5, 6, 7)), ["lunarlander"], 200, 0)
    assert table["verdict"].tolist() == ["reproduced", "not run in this profile", "not run in this profile"]


ROW = {"id", "task", "source", "kind", "metric", "text", "paper_value", "seeds", "ours", "ci_low", "ci_high",
       "censored", "verdict"}


def pair(mine, versus, metric="advice_total", episodes=300):
    """Per-seed metrics of two methods on lunarlander: qdp-hrl's and td3's values of `metric`."""
    rows = [{"task": "lunarlander", "method": method, "seed": seed, metric: value, "episodes": episodes}
            for method, values in (("qdp-hrl", mine), ("td3", versus)) for seed, value in enumerate(values)]
    rows.append({"task": "walker2d", "method": "qdp-hrl", "seed": 9, metric: -1e9, "episodes": 1})  # other task
    return pd.DataFrame(rows)


def test_every_verdict_row_copies_its_claim_and_has_the_same_columns():
    claims = [claim_of("value", "advice_total", paper_value=2.0, tolerance=0.1, source="Fig. 9", text="t"),
              claim_of("less", "advice_total", id="l"), claim_of("more", "advice_total", id="m"),
              claim_of("close", "advice_total", id="c", tolerance=1.0)]
    for claim in claims:
        for metrics_ in (pair((1.0, 2.0, 3.0), (2.0, 2.0, 2.0)), pair((1.0, 2.0), (2.0, 2.0))):  # 3 seeds, then 2
            row = judge(claim, metrics_, reps=200)
            assert set(row) == ROW, claim["kind"]
            assert {k: row[k] for k in ("id", "task", "source", "kind", "metric", "text")} == {
                k: claim[k] for k in ("id", "task", "source", "kind", "metric", "text")}
            assert row["paper_value"] == claim.get("paper_value") and row["censored"] == 0
            assert row["seeds"] == len(metrics_[(metrics_["method"] == "qdp-hrl")
                                                & (metrics_["task"] == "lunarlander")])
            if row["seeds"] < 3:
                assert row["verdict"] == "not enough budget/seeds to say"


def test_verdicts_are_deterministic_and_use_the_seed_given():
    spread = pair((1.0, 5.3, 2.2, 8.9, 3.1), (3.4, 1.1, 4.7, 2.0, 0.6))
    for kind in ("less", "more", "close", "value"):
        claim = claim_of(kind, "advice_total", tolerance=0.5, paper_value=3.0)
        first, again = judge(claim, spread, reps=300), judge(claim, spread, reps=300, seed=0)
        assert first == again, kind  # the default seed is 0, and a seed fixes the bootstrap
        assert judge(claim, spread, reps=300, seed=1)["ci_low"] != first["ci_low"], kind


def test_more_and_less_turn_exactly_at_a_zero_difference():
    more, less = claim_of("more", "advice_total"), claim_of("less", "advice_total")
    lack = "not enough budget/seeds to say"
    assert judge(more, pair((2.0,) * 3, (2.0,) * 3))["verdict"] == lack  # the interval is the point 0
    assert judge(less, pair((2.0,) * 3, (2.0,) * 3))["verdict"] == lack
    assert judge(more, pair((2.5,) * 3, (2.0,) * 3))["verdict"] == "reproduced"  # +0.5: a point above 0, below 1
    assert judge(less, pair((2.0,) * 3, (2.5,) * 3))["verdict"] == "reproduced"
    assert judge(more, pair((1.5,) * 3, (2.0,) * 3))["verdict"] == "not reproduced"  # -0.5
    assert judge(less, pair((2.5,) * 3, (2.0,) * 3))["verdict"] == "not reproduced"
    straddle = pair((0.0, 0.5, 1.0), (0.4,) * 3)  # +0.1, interval about [-0.23, 0.43]: inside (-1, 1), across 0
    assert judge(more, straddle)["verdict"] == lack
    assert judge(less, pair((0.4,) * 3, (0.0, 0.5, 1.0)))["verdict"] == lack


def test_a_censored_method_in_a_less_claim_decides_only_slower():
    claim = claim_of("less", "convergence")
    lack = "not enough budget/seeds to say"
    # qdp-hrl never converged in 100 episodes (bounds 100); td3 converged at the episodes given
    at = lambda versus: judge(claim, pair((np.nan,) * 3, versus, metric="convergence", episodes=100))
    assert at((100.0,) * 3)["verdict"] == lack and at((100.0,) * 3)["censored"] == 3  # upper bound of td3 - qdp: 0
    assert at((100.5,) * 3)["verdict"] == lack                                          # 0.5: not below 0
    assert at((99.5,) * 3)["verdict"] == "not reproduced"                               # td3 surely faster
    mixed = judge(claim, pair((np.nan, 30.0, 40.0), (50.0,) * 3, metric="convergence", episodes=100))
    assert mixed["censored"] == 1 and mixed["verdict"] == lack  # bound 100 > 50: qdp-hrl may still be slower
    versus_cut = judge(claim, pair((30.0,) * 3, (np.nan, 60.0, 70.0), metric="convergence", episodes=100))
    assert versus_cut["censored"] == 1 and versus_cut["verdict"] == "reproduced"


def test_close_turns_exactly_at_the_tolerance():
    claim = claim_of("close", "advice_total", tolerance=1.0)  # judged on td3 - qdp-hrl
    lack = "not enough budget/seeds to say"
    verdict = lambda mine, versus: judge(claim, pair(mine, versus))["verdict"]
    assert verdict((0.0,) * 3, (1.0,) * 3) == "reproduced"   # the point +1: on the edge, inside
    assert verdict((1.0,) * 3, (0.0,) * 3) == "reproduced"   # the point -1
    # td3 - qdp-hrl in {1, 1, 2} per seed: the interval starts at exactly 1 (a bootstrap draws all-1 often)
    assert verdict((0.0,) * 3, (1.0, 1.0, 2.0)) == lack
    assert verdict((0.0,) * 3, (-1.0, -1.0, -2.0)) == lack   # ends at exactly -1
    assert verdict((0.0,) * 3, (1.5,) * 3) == "not reproduced"


def test_a_value_claim_needs_three_finite_seeds_and_censored_seeds_show_only_later():
    claim = claim_of("value", "convergence", paper_value=100, tolerance=0.1)  # slack 10
    lack = "not enough budget/seeds to say"
    assert judge(claim, pair((100.0, 100.0), (1.0,) * 3, metric="convergence"))["verdict"] == lack  # 2 seeds
    # censored at exactly paper value + slack: not beyond it
    assert judge(claim, pair((np.nan,) * 3, (1,) * 3, metric="convergence", episodes=110))["verdict"] == lack
    late = judge(claim, pair((np.nan,) * 3, (1,) * 3, metric="convergence", episodes=111))
    assert late["verdict"] == "not reproduced" and late["censored"] == 3 and late["ours"] == 111


def test_judge_all_passes_its_seed_and_runs_a_claim_without_versus():
    from qdp.study.claims import judge_all

    spread = pair((1.0, 5.3, 2.2, 8.9, 3.1), (3.4, 1.1, 4.7, 2.0, 0.6))
    value = {k: v for k, v in claim_of("value", "advice_total", paper_value=4.0, tolerance=0.1).items()
             if k != "versus"}
    claims = [value, claim_of("more", "advice_total"), claim_of("more", "advice_total", task="pendulum")]
    table = judge_all(claims, spread, ["lunarlander"], 300, 7)
    assert table.iloc[0].drop("seeds_to_decide").to_dict() == judge(value, spread, 300, 7)
    more = judge(claims[1], spread, 300, 7)
    assert table.iloc[1].drop(["paper_value", "seeds_to_decide"]).to_dict() == {
        k: v for k, v in more.items() if k != "paper_value"}
    assert table.iloc[0]["ci_low"] != judge(value, spread, 300, 0)["ci_low"]  # the seed given, not the default
    assert table.iloc[2][["seeds", "censored", "verdict", "id", "task", "kind", "metric", "text", "source"]].tolist() \
        == [0, 0, "not run in this profile", "c", "pendulum", "more", "advice_total", "", ""]
    assert set(table.columns) == ROW | {"seeds_to_decide"}


def test_the_claims_file_is_checked_entry_by_entry(tmp_path):
    good = {"id": "a", "task": "pendulum", "source": "Fig. 4", "kind": "less", "metric": "convergence",
            "method": "qdp-hrl", "versus": "td3", "text": "faster"}
    cases = [({k: v for k, v in good.items() if k != "versus"}, r"claim a in .*missing \['versus'\]"),
             ({k: v for k, v in good.items() if k != "text"}, r"claim a in .*missing \['text'\]"),
             (good | {"kind": "value"}, r"claim a in .*unknown kind or missing \['paper_value', 'tolerance'\]"),
             (good | {"kind": "most"}, r"claim a in .*unknown kind or missing \[\]"),
             (good | {"kind": "close"}, r"missing \['tolerance'\]"),
             (good | {"kind": "close", "tolerance": 0.1}, r"claim a in .*kind 'close' takes no censored metric \(use"),
             (good | {"kind": "more"}, "claim a in .*kind 'more' takes no censored metric"),
             (good | {"kind": "more", "metric": "last_advice"}, "kind 'more' takes no censored metric \\(use 'less'")]
    cases.append(({k: v for k, v in good.items() if k != "id"}, r"claim \{.*'text': 'faster'.* missing \['id'\]"))
    for entry, message in cases:
        path = tmp_path / "claims.yaml"
        path.write_text(yaml.safe_dump([good, entry]))
        with pytest.raises(ValueError, match=message):
            load_claims(path)
    path.write_text(yaml.safe_dump([good, good | {"id": "b", "kind": "more", "metric": "success_rate"}]))
    assert [c["id"] for c in load_claims(path)] == ["a", "b"]


def test_per_seed_metrics_by_hand():
    from qdp.study.claims import per_seed_metrics

    # td3 seed 1 then phrl seed 0, four episodes of 10 steps each; success above 50, gate 0, window 2
    runs = []
    for method, seed, returns, advice in (("td3", 1, [10.0, 50.0, 60.0, 70.0], [0, 0, 0, 0]),
                                          ("phrl", 0, [-5.0, 20.0, 51.0, 90.0], [2, 1, 0, 0])):
        for i, (ret, adv) in enumerate(zip(returns, advice)):
            runs.append({"method": method, "seed": seed, "episode": i + 1, "step": 10 * (i + 1), "length": 10,
                         "return_raw": ret, "advice": adv, "queries": adv + 1, "r_episode": [-1.0, 1.0, -1.0, 1.0][i]})
    episodes = pd.concat([pd.DataFrame(runs[3::-1]), pd.DataFrame(runs[:3:-1])])  # td3 first, episodes reversed
    evals = pd.DataFrame({"method": ["td3", "td3", "phrl", "phrl", "td3"], "seed": [1, 1, 0, 0, 0],
                          "step": [40, 20, 20, 40, 40], "return_raw_mean": [65.0, 30.0, 10.0, 80.0, -999.0]})
    table = per_seed_metrics(episodes, evals, "lunarlander", 50.0, 0.0, -100.0, 100.0, 2)
    assert table.to_dict("records") == [  # in the order the runs come (td3 first)
        {"task": "lunarlander", "method": "td3", "seed": 1, "episodes": 4, "steps": 40, "convergence": 3.0,
         "last_advice": 0.0, "advice_total": 0, "queries_total": 4, "success_rate": 0.5, "monitoring_steps": 30,
         "final_return": 65.0, "final_score": 0.825},  # 50 is no success: above 50 counts
        {"task": "lunarlander", "method": "phrl", "seed": 0, "episodes": 4, "steps": 40, "convergence": 4.0,
         "last_advice": 2.0, "advice_total": 3, "queries_total": 7, "success_rate": 0.5, "monitoring_steps": 30,
         "final_return": 80.0, "final_score": 0.9}]
    alone = per_seed_metrics(episodes, evals[evals["method"] == "phrl"], "lunarlander", 50.0, 0.0, -100.0, 100.0, 2)
    assert np.isnan(alone.loc[0, "final_return"]) and np.isnan(alone.loc[0, "final_score"])  # td3 never evaluated


def test_difference_interval_is_the_2_5_and_97_5_percentiles_of_resampled_means():
    from qdp.study.claims import _difference_ci

    # the mean of 15 draws from ten 1s and five 0s is Binomial(15, 2/3) / 15: its 2.5% quantile is 6/15 (the 3.5%
    # one 7/15) and its 97.5% quantile 13/15 (the 98.5% one 14/15), each 0.4% of probability away from the next
    diff, low, high = _difference_ci(np.array([1.0] * 10 + [0.0] * 5), np.array([0.0]), reps=20_000, seed=0)
    assert (diff, low, high) == (pytest.approx(2 / 3), pytest.approx(6 / 15), pytest.approx(13 / 15))
    assert _difference_ci(np.array([1.0] * 10 + [0.0] * 5), np.array([0.0, 1.0]), 2000, 3) == \
        _difference_ci(np.array([1.0] * 10 + [0.0] * 5), np.array([0.0, 1.0]), 2000, 3)  # seeded


def test_human_cost_table_by_hand():
    rows = [{"task": task, "method": method, "seed": seed, "queries_total": q, "advice_total": a, "last_advice": last,
             "monitoring_steps": m, "final_return": r}
            for task, method, seed, q, a, last, m, r in [
                ("walker2d", "td3", 0, 0, 0, 0.0, 500, 10.0), ("walker2d", "td3", 1, 0, 0, 0.0, 700, 30.0),
                ("walker2d", "qdp-hrl", 0, 9, 1, 4.0, 250, 21.0), ("walker2d", "qdp-hrl", 1, 11, 1, 6.0, 250, 21.0),
                ("pendulum", "td3", 0, 0, 0, 0.0, 100, -200.0), ("pendulum", "phrl", 0, 40, 30, np.nan, 90, -140.0)]]
    table = human_cost(pd.DataFrame(rows), fps={"walker2d": 125.0, "pendulum": 30.0})
    assert list(table.columns) == ["task", "method", "seeds", "prompts", "advice_total", "last_advice",
                                   "monitoring_steps", "watch_min_at_render_rate", "final_return",
                                   "return_gain_vs_td3", "gain_per_advice"]
    assert table[["task", "method"]].values.tolist() == [["walker2d", "td3"], ["walker2d", "qdp-hrl"],
                                                         ["pendulum", "td3"], ["pendulum", "phrl"]]  # as they came
    expected = [[2, 0.0, 0.0, 0.0, 600.0, 600 / 125 / 60, 20.0, 0.0],
                [2, 10.0, 1.0, 5.0, 250.0, 250 / 125 / 60, 21.0, 1.0],
                [1, 0.0, 0.0, 0.0, 100.0, 100 / 30 / 60, -200.0, 0.0],
                [1, 40.0, 30.0, np.nan, 90.0, 90 / 30 / 60, -140.0, 60.0]]
    np.testing.assert_allclose(table.iloc[:, 2:-1].to_numpy(float), expected)
    np.testing.assert_allclose(table["gain_per_advice"], [np.nan, 1.0, np.nan, 2.0])  # one advice: gain / 1
    assert "watch_min_at_render_rate" not in human_cost(pd.DataFrame(rows)).columns  # no fps: no minutes
    # asked but never advised (an advisor that always abstained) and still ahead of TD3: no gain per advice
    rows.append({**rows[2], "method": "qdp-subhrl", "advice_total": 0, "final_return": 25.0})
    table = human_cost(pd.DataFrame(rows)).set_index(["task", "method"])
    assert table.loc[("walker2d", "qdp-subhrl"), "return_gain_vs_td3"] == 5.0
    assert np.isnan(table.loc[("walker2d", "qdp-subhrl"), "gain_per_advice"])


def test_less_with_both_sides_censored_or_a_missing_value_decides_nothing():
    claim = claim_of("less", "convergence")
    lack = "not enough budget/seeds to say"
    both = judge(claim, pair((np.nan, 30.0, 40.0), (np.nan, np.nan, 50.0), metric="convergence", episodes=100))
    assert both["verdict"] == lack and both["censored"] == 3 and np.isnan(both["ours"])
    # a metric that is not censored but missing for a seed (no evaluation): no verdict, nothing censored
    score = judge(claim_of("less", "final_score"), pair((0.1, np.nan, 0.2), (0.5, 0.6, 0.7), metric="final_score"))
    assert score["verdict"] == lack and score["censored"] == 0 and np.isnan(score["ci_low"])


def test_the_censored_method_branch_is_seeded_too():
    claim = claim_of("less", "convergence")
    data = pair((np.nan, 30.0, 41.0, 52.0), (20.0, 35.0, 33.0, 60.0), metric="convergence", episodes=100)
    assert judge(claim, data, reps=300, seed=4) == judge(claim, data, reps=300, seed=4)


def test_seeds_to_decide_by_hand():
    from qdp.study.claims import LACK, seeds_to_decide

    def undecided(ours, low, high, seeds=5, censored=0, verdict=LACK):
        return {"ours": ours, "ci_low": low, "ci_high": high, "seeds": seeds, "censored": censored, "verdict": verdict}

    none = pair((1.0, 2.0, 3.0), (-10.0, -20.0, -30.0))
    # half-width 1 at distance 0.5 from 0: 5 seeds x (2.8 / 1.96 x 1 / 0.5)^2 = 40.8 -> 41
    assert seeds_to_decide(claim_of("more", "advice_total"), undecided(0.5, -0.5, 1.5), none) == 41
    # a negative difference is as far from 0: half-width 1 at 0.25, 5 x (2.8 / 1.96 x 4)^2 = 163.3 -> 164
    assert seeds_to_decide(claim_of("less", "advice_total"), undecided(-0.25, -1.25, 0.75), none) == 164
    close = claim_of("close", "advice_total", tolerance=0.1)
    assert seeds_to_decide(close, undecided(0.15, -0.05, 0.35), none) == 164  # outside the tolerance by 0.05
    assert seeds_to_decide(close, undecided(-0.15, -0.35, 0.05), none) == 164  # on the other side alike
    assert seeds_to_decide(close, undecided(0.02, -0.08, 0.12), none) == 16  # inside by 0.08: 15.9 -> 16
    # relative: 0.1 x |mean of versus (td3: -20)| = 2; 1 from it, half-width 3, 3 seeds: 3 x (2.8/1.96 x 3)^2 -> 56
    # (a tolerance of 0.1 / 20 would leave 3 - 0.005 to go: 7 seeds)
    relative = claim_of("close", "advice_total", tolerance=0.1, relative=True)
    assert seeds_to_decide(relative, undecided(3.0, 0.0, 6.0, seeds=3), none) == 56
    assert seeds_to_decide(claim_of("more", "advice_total"), undecided(0.0, -1.0, 1.0), none) == float("inf")
    assert seeds_to_decide(close, undecided(0.1, -0.2, 0.4), none) == float("inf")  # exactly at the tolerance
    for claim, row in ((claim_of("more", "advice_total"), undecided(0.5, 0.1, 0.9, verdict="reproduced")),
                       (claim_of("less", "convergence"), undecided(0.5, -0.5, 1.5, censored=2)),  # budget, not seeds
                       (claim_of("value", "advice_total", paper_value=1.0, tolerance=0.1), undecided(0.5, -0.5, 1.5)),
                       (claim_of("more", "advice_total"), undecided(float("nan"), float("nan"), float("nan")))):
        assert np.isnan(seeds_to_decide(claim, row, none)), claim["kind"]


def test_judge_all_gives_the_seeds_to_decide_of_each_claim():
    from qdp.study.claims import judge_all, seeds_to_decide

    spread = pair((1.0, 5.3, 2.2, 8.9, 3.1), (3.4, 1.1, 4.7, 2.0, 0.6))
    claims = [claim_of("more", "advice_total"), claim_of("less", "advice_total", factor=0.1),
              claim_of("close", "advice_total", tolerance=0.5, relative=True)]  # needs the metrics: versus's mean
    table = judge_all(claims, spread, ["lunarlander"], 300, 0)
    undecided, decided, relative = (table.iloc[i].to_dict() for i in range(3))
    assert undecided["verdict"] == relative["verdict"] == "not enough budget/seeds to say"
    assert decided["verdict"] == "not reproduced"
    assert undecided["seeds_to_decide"] == seeds_to_decide(claims[0], judge(claims[0], spread, 300, 0), spread) > 5
    assert relative["seeds_to_decide"] == seeds_to_decide(claims[2], judge(claims[2], spread, 300, 0), spread) > 5
    assert np.isnan(decided["seeds_to_decide"])


def test_success_rates_at_their_floor_on_both_sides_decide_nothing():
    from qdp.study.claims import seeds_to_decide

    zero, some = (0.0, 0.0, 0.0), (0.01, 0.02, 0.03)
    for kind in ("more", "less", "close"):
        claim = claim_of(kind, "success_rate", tolerance=0.1)
        row = judge(claim, pair(zero, zero, "success_rate"), reps=200)
        assert (row["verdict"], row["ours"], row["ci_low"], row["ci_high"], row["censored"]) == (
            "not enough budget/seeds to say", 0.0, 0.0, 0.0, 0), kind  # not "close": no episode passed the threshold
        assert set(row) == ROW  # the same columns as a judged row
        assert np.isnan(seeds_to_decide(claim, row, pair(zero, zero, "success_rate")))  # a longer budget decides
    more = judge(claim_of("more", "success_rate"), pair(some, zero, "success_rate"), reps=200)
    assert more["verdict"] == "reproduced"
    assert judge(claim_of("close", "success_rate", tolerance=0.1), pair(some, zero, "success_rate"),
                 reps=200)["verdict"] == "reproduced"  # one side off the floor: judged as usual
    assert judge(claim_of("close", "advice_total", tolerance=0.1), pair(zero, zero), reps=200)["verdict"] == \
        "reproduced"  # the floor is the success rate's only


def test_a_row_without_a_censored_count_has_none():
    """The report asks waits_on_budget about rows it builds (tests/test_report.py) that may not carry `censored`:
    none censored, so a claim with an interval of some width waits on seeds, not on a budget."""
    from qdp.study.claims import waits_on_budget

    assert waits_on_budget("more", {"ci_low": -1.0, "ci_high": 1.0}) is False
    assert waits_on_budget("more", {"ci_low": -1.0, "ci_high": 1.0, "censored": 1}) is True
    assert waits_on_budget("more", {"ci_low": 0.0, "ci_high": 0.0}) is True  # zero width: at a floor
    assert waits_on_budget("value", {}) is True
