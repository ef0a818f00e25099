"""The HTML report reads like a results section: summary first, claims linked to figures, readable numbers."""

import re

import pandas as pd

from qdp.study.report import build, number


def claims():
    rows = [
        ("pendulum_faster", "pendulum", "Fig. 4", "less", "convergence", None, 4.0, 1.0, 9.0, 2, "reproduced"),
        ("fewer_pendulum", "pendulum", "Fig. 6", "less", "advice_total", None, 1234.0, 900.0, 1500.0, 0,
         "not reproduced"),
        ("lunar_conv_qdp", "lunarlander", "Fig. 8", "value", "convergence", 120.0, 151.0, 140.0, 160.0, 3,
         "not enough budget/seeds to say"),
        ("pendulum_matched_score", "pendulum", "extension", "more", "final_score", None, 0.1, -0.1, 0.3, 0,
         "not enough budget/seeds to say"),
        ("walker_conv_qdp", "walker2d", "Fig. 16", "value", "convergence", 1000.0, None, None, None, 0,
         "not run in this profile"),
    ]
    names = ["id", "task", "source", "kind", "metric", "paper_value", "ours", "ci_low", "ci_high", "censored",
             "verdict"]
    frame = pd.DataFrame(rows, columns=names)
    frame["text"] = frame["id"]
    frame["seeds"] = 3
    frame["seeds_to_decide"] = [float("nan"), float("nan"), float("nan"), 41.0, float("nan")]
    return frame


def test_report_order_links_and_numbers(tmp_path):
    png = tmp_path / "f.png"
    png.write_bytes(b"\x89PNG fake")
    figures = {f"pendulum_{k}": png for k in ("reward", "success", "suggestions")} | {"performance_profile": png}
    summary = pd.DataFrame({"task": ["pendulum"], "method": ["qdp-hrl"], "seeds": [3], "final_return_mean": [-176.23],
                            "success_rate_mean": [0.391], "advice_total_mean": [12345.0]})
    per_seed = pd.DataFrame({"task": ["pendulum"], "method": ["td3"], "seed": [0], "final_return": [-1.58e3]})
    page = tmp_path / "index.html"
    build(page, "replication", ["pendulum", "lunarlander"], figures, {"reward": "Reward caption"},
          {"claims": claims(), "summary": summary, "per_seed": per_seed}, {}, {"git": "x"})
    text = page.read_text()
    order = [text.index(marker) for marker in ("<h2>Summary</h2>", "<h2 id='claims'>", "id='task-pendulum'",
                                               "<h2>Across tasks</h2>", "<summary>Per seed")]
    assert order == sorted(order)
    assert "Of the <b>3</b> claims of the paper checked here, <b>1</b> reproduced, <b>1</b> did not, and " \
           "<b>1</b> could not be decided" in text
    for anchor in re.findall(r"<a href='#([^']+)'>", text):  # every claim's figure link lands on a figure
        assert f"id='{anchor}'" in text, anchor
    assert "QDP-HRL" in text and "qdp-hrl</td>" not in text  # method names, not ids
    assert "12,345" in text and "39%" in text and "−" not in number(-1580.0) and "-1,580" in text
    assert not re.search(r"\de[+-]\d", text.split("<details><summary>Configuration")[0])  # no 1e+03
    assert "≥ 151 [140, 160]" in text  # a censored value is a lower bound
    assert "Of the undecided, 1 wait on a longer budget" in text and "and 0 on more seeds" in text
    matched = text[text.index(">pendulum_matched_score<"):]
    assert matched.index("~41 seeds") < matched.index("</tr>")  # the extension row's last cell


def test_what_would_decide_a_claim():
    from qdp.study.report import _decided_by

    lack = "not enough budget/seeds to say"
    assert _decided_by({"verdict": "reproduced", "seeds_to_decide": 9.0}) == ""
    assert _decided_by({"verdict": lack, "seeds_to_decide": 1234.0, "kind": "more"}) == "~1,234 seeds"
    assert _decided_by({"verdict": lack, "seeds_to_decide": float("inf")}) == "no difference measured"
    assert _decided_by({"verdict": lack, "seeds_to_decide": float("nan"), "censored": 2}) == "a longer budget"
    assert _decided_by({"verdict": lack, "seeds_to_decide": float("nan"), "kind": "value"}) == "a longer budget"
    assert _decided_by({"verdict": lack, "seeds_to_decide": float("nan"), "kind": "more"}) == "≥ 3 seeds"
    at_floor = {"verdict": lack, "seeds_to_decide": float("nan"), "kind": "close", "ci_low": 0.0, "ci_high": 0.0}
    assert _decided_by(at_floor) == "a longer budget"


def test_number_formats():
    assert number(float("nan")) == "–" and number(None) == "–"
    assert number(0.391, "success_rate") == "39%" and number(12345.0) == "12,345"
    assert number(-176.23) == "-176" and number(12.345) == "12.3" and number(0.1234) == "0.12"
    assert number(35.333, "last_advice") == "35"


def test_the_aggregates_name_the_tasks_left_out():
    from qdp.study.report import aggregates_words

    table = pd.DataFrame({"method": ["td3"], "metric": ["IQM"], "value": [0.5], "tasks": ["lunarlander walker2d"]})
    words = aggregates_words(table, ["pendulum", "lunarlander", "walker2d"])
    assert "Left out: Pendulum" in words and "does not beat the random policy" in words
    assert "Left out" not in aggregates_words(table, ["lunarlander", "walker2d"])
    assert "No cross-task aggregate" in aggregates_words(table.iloc[:0], ["pendulum"])
