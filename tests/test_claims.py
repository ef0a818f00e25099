"""Claim verdicts and human cost on hand-made per-seed metrics."""

from pathlib import Path

import numpy as np
import pandas as pd

from qdp.claims import human_cost, judge, load_claims

CLAIMS = Path(__file__).resolve().parent.parent / "analysis" / "reference" / "paper_claims.yaml"


def metrics(qdp_conv, td3_conv, qdp_advice=(10, 12, 11), phrl_advice=(50, 55, 60)):
    rows = []
    for method, conv, advice in (("qdp-hrl", qdp_conv, qdp_advice), ("td3", td3_conv, (0, 0, 0)),
                                 ("phrl", td3_conv, phrl_advice)):
        for seed, (c, a) in enumerate(zip(conv, advice)):
            rows.append({"task": "lunarlander", "method": method, "seed": seed, "convergence": c,
                         "advice_total": a, "last_advice": 5 if a else 0, "monitoring_steps": 100,
                         "final_return": 100.0 + a, "final_score": 0.5})
    return pd.DataFrame(rows)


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
    assert {c["kind"] for c in claims} == {"value", "less", "close"}
    assert any(c["id"] == "lunar_conv_qdp" and c["paper_value"] == 120 for c in claims)


def test_human_cost_gain_per_advice():
    table = human_cost(metrics((1, 1, 1), (1, 1, 1))).set_index("method")
    assert table.loc["td3", "return_gain_vs_td3"] == 0 and np.isnan(table.loc["td3", "gain_per_advice"])
    assert np.isclose(table.loc["qdp-hrl", "gain_per_advice"], 11.0 / 11.0)


def test_two_seeds_give_no_verdict():
    claim = {"id": "y", "task": "lunarlander", "source": "", "kind": "less", "metric": "advice_total",
             "method": "qdp-hrl", "versus": "phrl", "text": ""}
    two = metrics((1, 1), (1, 1), qdp_advice=(1, 2), phrl_advice=(50, 60))
    assert judge(claim, two)["verdict"].startswith("not enough")


def test_advice_until_the_end_has_no_last_episode():
    from qdp.claims import per_seed_metrics

    episodes = pd.DataFrame({"method": "phrl", "seed": 0, "episode": range(1, 11), "step": range(100, 1100, 100),
                             "length": 100, "return_raw": -100.0, "advice": [1] * 10, "queries": 1,
                             "r_episode": -100.0})
    evals = pd.DataFrame({"method": ["phrl"], "seed": [0], "step": [1000], "return_raw_mean": [-100.0]})
    row = per_seed_metrics(episodes, evals, "lunarlander", 200, 150, -200, 200, 3).iloc[0]
    assert np.isnan(row["last_advice"])
    episodes["advice"] = [1, 1, 1] + [0] * 7
    assert per_seed_metrics(episodes, evals, "lunarlander", 200, 150, -200, 200, 3).iloc[0]["last_advice"] == 3
