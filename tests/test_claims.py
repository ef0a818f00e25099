"""Claim verdicts and human cost on hand-made per-seed metrics."""

from pathlib import Path

import numpy as np
import pandas as pd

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
