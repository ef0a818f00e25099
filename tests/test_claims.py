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
                         "convergence_first": c, "convergence_first_steps": 100 * c, "steps": 100 * episodes,
                         "convergence_eval": c, "evaluations": 1,
                         "advice_total": a, "queries_total": 2 * a, "last_advice": 5 if a else 0,
                         "monitoring_steps": 100,
                         "final_return": 100.0 + a, "final_score": 0.5, "success_rate": r,
                         "episodes": episodes})
    return pd.DataFrame(rows)


def claim_of(kind, metric, **extra):
    return {"id": "c", "task": "lunarlander", "source": "", "kind": kind, "metric": metric, "method": "qdp-hrl",
            "versus": "td3", "text": ""} | extra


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


def test_claims_of_tasks_or_methods_not_run_say_so():
    from qdp.study.claims import judge_all

    claims = [claim_of("less", "convergence"), claim_of("less", "convergence", task="walker2d"),
              claim_of("less", "convergence", versus="phrl-matched")]
    table = judge_all(claims, metrics((1, 2, 3), (5, 6, 7)), ["lunarlander"], 200, 0)
    assert table["verdict"].tolist() == ["reproduced", "not run in this profile", "not run in this profile"]
    # a family of one comparison: its q is its p; claims not run have none
    assert table["q_value"][0] == pytest.approx(table["p_value"][0]) and table["q_value"][1:].isna().all()


ROW = {"id", "task", "source", "kind", "metric", "text", "paper_value", "seeds", "ours", "ci_low", "ci_high",
       "level", "p_value", "p_against", "censored", "leans", "seeds_to_decide", "verdict", "paired", "check", "reading",
       "why", "other_readings", "robust", "one_seed_out", "decided_by", "break_even_p"}
"""The columns of every judged row of claims.csv (tests/test_claim_rules.py checks them)."""


def pair(mine, versus, metric="advice_total", episodes=300):
    """Per-seed metrics of two methods on lunarlander: qdp-hrl's and td3's values of `metric`."""
    rows = [{"task": "lunarlander", "method": method, "seed": seed, metric: value, "episodes": episodes}
            for method, values in (("qdp-hrl", mine), ("td3", versus)) for seed, value in enumerate(values)]
    rows.append({"task": "walker2d", "method": "qdp-hrl", "seed": 9, metric: -1e9, "episodes": 1})  # other task
    return pd.DataFrame(rows)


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
    paired = r"claim a in .*'paired' is true or false, and only for a 'less' or 'more' claim"
    typo = r"claim a in .*unknown key\(s\) \['paried'\]; a claim's keys are \['check', 'factor'"
    cases += [(good | {"paried": True}, typo),
              (good | {"kind": "close", "tolerance": 0.1, "metric": "advice_total", "paired": True},
               paired + r" \(got True on a 'close' claim\)"),
              (good | {"paired": "yes"}, paired + r" \(got 'yes' on a 'less' claim\)")]
    for entry, message in cases:
        path = tmp_path / "claims.yaml"
        path.write_text(yaml.safe_dump([good, entry]))
        with pytest.raises(ValueError, match=message):
            load_claims(path)
    path.write_text(yaml.safe_dump([good, good | {"id": "b", "kind": "more", "metric": "success_rate"},
                                    good | {"id": "c", "metric": "final_score", "paired": True},
                                    good | {"id": "d", "paired": True}]))
    assert [c["id"] for c in load_claims(path)] == ["a", "b", "c", "d"]


def test_per_seed_metrics_by_hand():
    from qdp.study.claims import per_seed_metrics

    # td3 seed 1 then phrl seed 0, four episodes of 10 steps each; success above 50, gate 0, window 2
    runs = []
    for method, seed, returns, advice in (("td3", 1, [10.0, 50.0, 60.0, 70.0], [0, 0, 0, 0]),
                                          ("phrl", 0, [-5.0, 20.0, 51.0, 90.0], [2, 1, 0, 0])):
        for i, (ret, adv) in enumerate(zip(returns, advice)):
            runs.append({"method": method, "seed": seed, "episode": i + 1, "step": 10 * (i + 1), "length": 10,
                         "return_raw": ret, "advice": adv, "queries": adv + 1, "r_episode": [-1.0, 1.0, -1.0, 1.0][i],
                         "switches": int(adv > 0)})
    episodes = pd.concat([pd.DataFrame(runs[3::-1]), pd.DataFrame(runs[:3:-1])])  # td3 first, episodes reversed
    evals = pd.DataFrame({"method": ["td3", "td3", "phrl", "phrl", "td3"], "seed": [1, 1, 0, 0, 0],
                          "step": [40, 20, 20, 40, 40], "return_raw_mean": [65.0, 30.0, 10.0, 80.0, -999.0]})
    table = per_seed_metrics(episodes, evals, "lunarlander", 50.0, 0.0, -100.0, 100.0, 2)
    assert table.to_dict("records") == [  # in the order the runs come (td3 first)
        # td3: moving averages (window 2) 10, 30, 55, 65: above 50 first at episode 3, and stays; the last 10% of its
        # 4 episodes is the last one (70); its evals 30 (step 20) and 65 (step 40): the last 3 are those two (47.5)
        {"task": "lunarlander", "method": "td3", "seed": 1, "episodes": 4, "steps": 40, "convergence": 3.0,
         "convergence_first": 3.0, "convergence_first_steps": 30.0, "convergence_eval": 4.0, "evaluations": 2,
         "last_advice": 0.0, "advice_total": 0, "queries_total": 4, "switches_total": 0.0,
         "success_rate": 0.5,
         "monitoring_steps": 30, "final_return": 65.0, "final_score": 0.825, "final_score_last3": 0.7375,
         "final_return_train": 70.0, "final_score_train": 0.85, "final_advice_share": 0.0},  # above 50 counts
        # phrl: moving averages -5, 7.5, 35.5, 70.5: above 50 first at episode 4; evals 10 and 80 (45)
        {"task": "lunarlander", "method": "phrl", "seed": 0, "episodes": 4, "steps": 40, "convergence": 4.0,
         "convergence_first": 4.0, "convergence_first_steps": 40.0, "convergence_eval": 4.0, "evaluations": 2,
         "last_advice": 2.0, "advice_total": 3, "queries_total": 7, "switches_total": 2.0,
         "success_rate": 0.5,
         "monitoring_steps": 30, "final_return": 80.0, "final_score": 0.9, "final_score_last3": 0.725,
         "final_return_train": 90.0, "final_score_train": 0.95, "final_advice_share": 0.0}]
    # the expert's share of the training reading: advised steps over the steps of the episodes it averages
    flown = episodes.assign(advice=[4 if e == 4 else a for e, a in zip(episodes["episode"], episodes["advice"])],
                            length=[20 if e == 4 else 10 for e in episodes["episode"]])
    shares = per_seed_metrics(flown, evals, "lunarlander", 50.0, 0.0, -100.0, 100.0, 2)["final_advice_share"]
    assert list(shares) == [0.2, 0.2]  # 4 of episode 4's 20 steps, both runs
    alone = per_seed_metrics(episodes, evals[evals["method"] == "phrl"], "lunarlander", 50.0, 0.0, -100.0, 100.0, 2)
    assert np.isnan(alone.loc[0, "final_return"]) and np.isnan(alone.loc[0, "final_score"])  # td3 never evaluated
    assert np.isnan(alone.loc[0, "convergence_eval"]) and alone.loc[0, "evaluations"] == 0
    # the agent alone: phrl's evaluation at step 20 passing 50 -> the 2 episodes trained by then (its training
    # curve's moving average gets there at episode 4)
    early = per_seed_metrics(episodes, evals.assign(return_raw_mean=[65.0, 30.0, 60.0, 80.0, -999.0]),
                             "lunarlander", 50.0, 0.0, -100.0, 100.0, 2).set_index("method")
    assert early.loc["phrl", "convergence_eval"] == 2.0 and early.loc["phrl", "convergence_first"] == 4.0


def test_human_cost_table_by_hand():
    rows = [{"task": task, "method": method, "seed": seed, "queries_total": q, "advice_total": a, "last_advice": last,
             "monitoring_steps": m, "final_return": r}
            for task, method, seed, q, a, last, m, r in [
                ("walker2d", "td3", 0, 0, 0, 0.0, 500, 10.0), ("walker2d", "td3", 1, 0, 0, 0.0, 700, 30.0),
                ("walker2d", "qdp-hrl", 0, 9, 1, 4.0, 250, 21.0), ("walker2d", "qdp-hrl", 1, 11, 1, 6.0, 250, 21.0),
                ("pendulum", "td3", 0, 0, 0, 0.0, 100, -200.0), ("pendulum", "phrl", 0, 40, 30, np.nan, 90, -140.0)]]
    table = human_cost(pd.DataFrame(rows), fps={"walker2d": 125.0, "pendulum": 30.0})
    assert list(table.columns) == ["task", "method", "seeds", "prompts", "switches", "advice_total", "last_advice",
                                   "still_advised_seeds", "monitoring_steps", "watch_min_at_render_rate",
                                   "final_return", "return_gain_vs_td3", "gain_per_advice"]
    assert table[["task", "method"]].values.tolist() == [["walker2d", "td3"], ["walker2d", "qdp-hrl"],
                                                         ["pendulum", "td3"], ["pendulum", "phrl"]]  # as they came
    nan = np.nan  # these rows have no switches_total (runs recorded before it): unknown
    expected = [[2, 0.0, nan, 0.0, 0.0, 0, 600.0, 600 / 125 / 60, 20.0, 0.0],
                [2, 10.0, nan, 1.0, 5.0, 0, 250.0, 250 / 125 / 60, 21.0, 1.0],
                [1, 0.0, nan, 0.0, 0.0, 0, 100.0, 100 / 30 / 60, -200.0, 0.0],
                [1, 40.0, nan, 30.0, nan, 1, 90.0, 90 / 30 / 60, -140.0, 60.0]]
    np.testing.assert_allclose(table.iloc[:, 2:-1].to_numpy(float), expected)
    np.testing.assert_allclose(table["gain_per_advice"], [np.nan, 1.0, np.nan, 2.0])  # one advice: gain / 1
    assert "watch_min_at_render_rate" not in human_cost(pd.DataFrame(rows)).columns  # no fps: no minutes
    # one seed still advised at its end: the method's last advised episode is unknown, not the other seed's 4
    still = human_cost(pd.DataFrame(rows).assign(last_advice=[0.0, 0.0, 4.0, np.nan, 0.0, np.nan]))
    assert np.isnan(still["last_advice"].iloc[1]) and still["still_advised_seeds"].tolist() == [0, 1, 0, 1]
    switched = human_cost(pd.DataFrame(rows).assign(switches_total=[0, 0, 3, 5, 0, 7]))
    assert switched["switches"].tolist() == [0, 4, 0, 7]  # the mean per seed
    # asked but never advised (an advisor that always abstained) and still ahead of TD3: no gain per advice
    rows.append({**rows[2], "method": "qdp-subhrl", "advice_total": 0, "final_return": 25.0})
    table = human_cost(pd.DataFrame(rows)).set_index(["task", "method"])
    assert table.loc[("walker2d", "qdp-subhrl"), "return_gain_vs_td3"] == 5.0
    assert np.isnan(table.loc[("walker2d", "qdp-subhrl"), "gain_per_advice"])




def test_the_training_tail_is_the_last_tenth_and_an_evaluation_at_the_threshold_has_not_passed_it():
    from qdp.study.claims import per_seed_metrics

    # 20 episodes: the last 10% are episodes 19 and 20 (returns 30 and 50: mean 40), not the last one alone
    returns = [0.0] * 18 + [30.0, 50.0]
    episodes = pd.DataFrame({"method": "td3", "seed": 0, "episode": range(1, 21), "step": range(10, 210, 10),
                             "length": 10, "return_raw": returns, "advice": 0, "queries": 0, "r_episode": 0.0,
                             "switches": 0})
    evals = pd.DataFrame({"method": "td3", "seed": 0, "step": [100, 200], "return_raw_mean": [50.0, 60.0]})
    row = per_seed_metrics(episodes, evals, "lunarlander", 50.0, 0.0, -100.0, 100.0, 2).iloc[0]
    assert row["final_return_train"] == 40.0 and row["final_score_train"] == 0.7
    # the evaluation at step 100 scored exactly 50, the threshold: not above it; the one at 200 is (20 episodes)
    assert row["convergence_eval"] == 20.0
    # a one-episode run's switches are its one episode's
    one = episodes.iloc[:1].assign(switches=3)
    assert per_seed_metrics(one, evals, "lunarlander", 50.0, 0.0, -100.0, 100.0, 2).iloc[0]["switches_total"] == 3.0
