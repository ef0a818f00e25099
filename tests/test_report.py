"""The HTML report reads like a results section: summary first, claims linked to figures, readable numbers."""

import re

import pandas as pd
import pytest

from conftest import png_header
from qdp.study.html_tables import number
from qdp.study.report import build, changed_folders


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
    frame["decided_by"] = ["", "", "a longer budget", "~41 seeds", ""]
    frame["leans"] = ["reproduced", "not", "not", "reproduced", ""]
    frame["reading"] = ["first crossing", "advice_total", "first crossing", "last 10% of training episodes", ""]
    frame["why"] = ["a reader sees the curve reach the level", "", "", "", ""]
    frame["other_readings"] = ["stays above to the end: reproduced", "", "", "last evaluation: reproduced", ""]
    frame["robust"] = [True, True, False, False, float("nan")]
    frame["one_seed_out"] = ["untestable at 3 seeds", "holds", "", "", ""]
    frame["p_value"] = [0.01, 0.0004, float("nan"), 0.2, float("nan")]
    frame["q_value"] = [0.015, 0.0012, float("nan"), 0.2, float("nan")]
    frame["level"] = [0.95, 0.95, 0.90, 0.95, float("nan")]
    frame["break_even_p"] = [float("nan"), 0.0712, float("nan"), float("nan"), float("nan")]
    return frame


def test_report_order_links_and_numbers(tmp_path):
    png = png_header(tmp_path / "f.png", 864)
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
    per_seed_html = text[text.index("<summary>Per seed (every run)</summary>"):]
    assert per_seed_html.index("<div class='scroll'>") < per_seed_html.index("<table>") \
        < per_seed_html.index("</div></details>")  # a table wider than the page scrolls in its own box
    assert "Of the <b>3</b> claims judged here, <b>1</b> reproduced and <b>1</b> not reproduced under the " \
           "false-discovery rule" in text
    assert re.search(r"not reproduced under the false-discovery rule \([^)]*\), 1 undecided; at each claim", text)
    assert "Of the 2 counted: <i>robust</i> (every reading of the claim gives the same verdict) <b>2</b>" in text
    assert "0.010<br><small>q 0.015</small>" in text and "&lt; 0.001<br><small>q 0.001</small>" in text
    assert "The 4 claims judged here are one family: a verdict counts in the summary only if its " \
           "Benjamini-Hochberg q over the family is at most 0.05" in text
    assert "any one seed of either method left out <b>1</b>" in text
    assert "any one seed out: untestable at 3 seeds" in text
    assert "<b>reproduced</b>: pendulum_faster; <b>not reproduced</b>: fewer_pendulum" in text  # the answer in words
    assert "Holds for PHRL's p above" not in text and "&lt; 0.001" in text  # fewer_pendulum did not hold; a tiny p
    from qdp.study.claims_table import _break_even
    assert "<br><small>Holds for PHRL's p above 0.071" in _break_even({"verdict": "reproduced", "break_even_p": 0.0712})
    assert _break_even({"verdict": "not enough budget/seeds to say", "break_even_p": 0.0712}) == ""
    assert "<i>reproduced</i>: stays above to the end" in text and "(every reading agrees)" in text
    for anchor in re.findall(r"<a href='#([^']+)'>", text):  # every claim's figure link lands on a figure
        assert f"id='{anchor}'" in text, anchor
    assert "QDP-HRL" in text and "qdp-hrl</td>" not in text  # method names, not ids
    assert "12,345" in text and "39%" in text and "−" not in number(-1580.0) and "-1,580" in text
    assert not re.search(r"\de[+-]\d", text.split("<details><summary>Configuration")[0])  # no 1e+03
    assert "≥ 151 [140, 160] (90%)" in text  # a censored value is a lower bound
    assert "1 undecided, waiting on a longer budget (1)." in text  # LunarLander's sentence
    matched = text[text.index(">pendulum_matched_score<"):]
    assert matched.index("~41 seeds; leans reproduced") < matched.index("</tr>")  # the extension row's last cell
    assert "(paper Fig. 4)" not in text or "Fig. 4, 8" not in text


def test_what_would_decide_a_claim_and_which_way_it_leans():
    from qdp.study.claims_table import _decided_by

    lack = "not enough budget/seeds to say"
    assert _decided_by({"verdict": "reproduced", "decided_by": "", "leans": "reproduced"}) == ""
    leaning = {"verdict": lack, "decided_by": "~12 seeds", "leans": "not"}
    assert _decided_by(leaning) == "~12 seeds; leans not reproduced"
    assert _decided_by({"verdict": lack, "decided_by": "a longer budget", "leans": ""}) == "a longer budget"


def test_captions_cite_the_tasks_own_figure_and_the_human_cost_table_speaks_words():
    from qdp.study.report import human_cost_table
    from qdp.study.words import task_caption

    caption = "Success rate per seed (paper Fig. 5, 9, 13, 17)."
    assert task_caption(caption, "lunarlander", "success") == "Success rate per seed (paper Fig. 9)."
    assert task_caption(caption, "walker2d", "final_score") == "Success rate per seed."
    cost = pd.DataFrame({"task": ["pendulum"] * 2, "method": ["td3", "qdp-hrl"], "seeds": [3, 3],
                         "prompts": [0.0, 900.0], "advice_total": [0.0, 700.0], "last_advice": [0.0, 36.0],
                         "monitoring_steps": [8000.0, 8000.0], "watch_min_at_render_rate": [4.4, 4.4],
                         "final_return": [-170.0, -171.0], "return_gain_vs_td3": [0.0, -1.0],
                         "gain_per_advice": [float("nan"), -1 / 700]})
    html_table = human_cost_table(cost)
    assert "watch_min_at_render_rate" not in html_table and "Minutes watched at the render rate" in html_table
    assert "Queries by the rule" in html_table  # the rule's asks, a capped rule's past its cap too: not prompts
    assert "-0.0014" in html_table and "-0.00<" not in html_table  # two significant digits
    td3 = html_table[html_table.index("<td>TD3</td>"):html_table.index("</tr>", html_table.index("<td>TD3</td>"))]
    assert td3.count("—") == 7  # a method that asks nothing: no prompts, advice, watching, gain
    cost["switches"] = [float("nan"), float("nan")]  # runs trained before context switches were counted
    html_table = human_cost_table(cost)  # a column of nothing but 'not recorded': a sentence instead
    assert "Context switches (" not in html_table
    assert html_table.endswith("<p>Context switches: not recorded (these runs' logs predate the count).</p>")
    cost = pd.concat([cost, cost.iloc[[1]].assign(task="lunarlander", switches=12.0)], ignore_index=True)
    html_table = human_cost_table(cost)  # one run counted them: the column, 'not recorded' where unknown
    td3 = html_table[html_table.index("<td>TD3</td>"):html_table.index("</tr>", html_table.index("<td>TD3</td>"))]
    assert td3.count("—") == 8 and "not recorded" not in td3  # does not apply, whatever the logs hold
    assert html_table.count("not recorded") == 1  # the advised row: unknown, not 'does not apply'


def test_a_report_from_a_modified_tree_says_so_first_and_cells_name_their_commit(tmp_path):
    png = png_header(tmp_path / "f.png", 864)
    page = tmp_path / "index.html"
    record = {"git": "abcdef1234567890", "versions": {"cpu_capability": "AVX2"},
              "config": {"total_steps": 300000, "td3": {"hidden_dtype": "float32", "compile": True}}}
    modelled = {"cpu_capability": "AVX512", "cpu_model": "AMD EPYC"}  # a record since the CPU model is kept
    cells = {"pendulum": {"td3": [record, record | {"git": "1234567890ab-dirty", "versions": modelled}]}}
    build(page, "p", ["pendulum"], {"pendulum_reward": png}, {}, {"claims": claims()}, {}, {"git": "ffff-dirty"},
          cells=cells)
    text = page.read_text()
    assert text.index("built from a modified tree") < text.index("<h2>Summary</h2>")
    assert "the paths changed are named): pendulum/td3 (modified paths not recorded)" in text
    row = text[text.index("<td>Pendulum</td><td>TD3</td>"):]
    row = row[:row.index("</tr>")]
    assert "abcdef123456" in row and "1234567890ab-dirty" in row and "AVX2" in row and "300,000" in row
    assert "AMD EPYC (AVX512)" in row
    clean = tmp_path / "clean.html"
    build(clean, "p", ["pendulum"], {}, {}, {"claims": claims()}, {}, {"git": "ffff"},
          cells={"pendulum": {"td3": [record]}})
    assert "modified tree" not in clean.read_text()
    named = tmp_path / "named.html"
    build(named, "p", ["pendulum"], {}, {}, {"claims": claims()}, {}, {"git": "ffff"},
          cells={"pendulum": {"td3": [record | {"git": "1234567890ab-dirty", "git_changes": ["qdp/engine/td3.py"]}]}})
    assert "the paths changed are named): pendulum/td3 (qdp/engine/td3.py)" in named.read_text()
    own = tmp_path / "own.html"
    changes = [f"results/replication/walker2d/{m}/seed{k}/episodes.csv" for m in ("td3", "phrl") for k in range(3)]
    build(own, "p", ["pendulum"], {}, {}, {"claims": claims()}, {},
          {"git": "ffff-dirty", "git_changes": [*changes, "results/replication/pendulum/td3/config.json", "qdp/x.py"]},
          cells={"pendulum": {"td3": [record]}})
    assert ("built from a modified tree</b> (uncommitted changes in qdp/x.py, results/replication/pendulum, "
            "results/replication/walker2d: no single commit holds all its tables were computed from)"
            ) in own.read_text()
    assert changed_folders([f"f{k}.py" for k in range(8)]) == "f0.py, f1.py, f2.py, f3.py, f4.py, f5.py and 2 more"


def test_number_formats():
    assert number(float("nan")) == "—" and number(None) == "—"
    assert number(0.391, "success_rate") == "39%" and number(12345.0) == "12,345"
    assert number(-176.23) == "-176" and number(12.345) == "12.3" and number(0.1234) == "0.12"
    assert number(35.333, "last_advice") == "35"


def test_a_difference_keeps_the_sign_of_a_bound_near_zero():
    from qdp.study.claims_table import _measured

    def cell(kind, metric, ours, low, high):
        return _measured(pd.Series({"kind": kind, "metric": metric, "ours": ours, "ci_low": low, "ci_high": high,
                                    "level": 0.95, "verdict": "not enough budget/seeds to say", "censored": 0}))

    assert cell("less", "convergence", 5.5, -0.43, 11.43) == "Δ 5.5 [-0.4, 11.4] (95%)"  # not "6 [-0, 11]"
    assert cell("more", "success_rate", 0.021, -0.004, 0.05) == "Δ 2.1% [-0.4%, 5.0%] (95%)"
    assert cell("less", "advice_total", 1234.0, 900.0, 1500.0) == "Δ 1,234 [900, 1,500] (95%)"
    assert cell("value", "convergence", 151.0, 140.0, 160.0) == "151 [140, 160] (95%)"  # a value: as `number`


def test_a_small_score_difference_shows_two_digits_of_its_intervals_width():
    from qdp.study.claims_table import _measured

    def cell(ours, low, high):
        return _measured(pd.Series({"kind": "more", "metric": "final_score", "ours": ours, "ci_low": low,
                                    "ci_high": high, "level": 0.95, "verdict": "not reproduced", "censored": 0}))

    assert cell(-0.0028, -0.0049, -0.0006) == "Δ -0.0028 [-0.0049, -0.0006] (95%)"  # not "-0.00 [-0.00, -0.00]"
    assert cell(0.0084, -0.0142, 0.0310) == "Δ 0.008 [-0.014, 0.031] (95%)"  # width 0.045: 3 decimals
    assert cell(-0.00002, -0.0001, 0.00006) == "Δ 0.0000 [-0.0001, 0.0001] (95%)"  # at most 4, no "-0.0000"
    assert cell(0.05, -0.02, 0.12) == "Δ 0.05 [-0.02, 0.12] (95%)"  # a wide interval: as before
    assert cell(0.05, float("nan"), float("nan")) == "Δ 0.05 [—, —] (95%)"


def test_a_study_of_its_own_claims_only_is_summed_up_by_them_under_its_own_question(tmp_path):
    page = tmp_path / "index.html"
    frame = claims()
    frame["source"] = "extension"
    frame = frame[frame["task"] == "pendulum"]  # 1 holds, 1 does not, 1 undecided
    config = {"title": "Which rule buys the most?", "extensions": "each rule against random asking"}
    build(page, "zoo", ["pendulum"], {}, {}, {"claims": frame}, {}, {"git": "x", "config": config})
    text = page.read_text()
    assert "<h1>Which rule buys the most? Study <code>zoo</code></h1>" in text
    assert ">holds</span>" in text and ">does not hold</span>" in text and ">reproduced</span>" not in text
    assert "<title>Which rule buys the most? — zoo</title>" in text
    assert "claims of the paper checked here" not in text and "Beyond the paper" not in text
    assert ("It checks none of the paper's claims: its 3 claims are its own (marked <i>extension</i>: each rule "
            "against random asking); <i>holds</i> means it holds in this study.") in text
    assert ("<b>holds</b>: pendulum_faster; <b>does not hold</b>: fewer_pendulum; 1 undecided, waiting on more "
            "seeds than this study has (1).") in text
    assert "<b>1</b> hold and <b>1</b> do not hold under the false-discovery rule" in text
    # the replication keeps its question and its words for the extension rows
    build(page, "replication", ["pendulum"], {}, {}, {"claims": claims()}, {}, {"git": "x", "config": {}})
    text = page.read_text()
    assert "<h1>Does QDP-HRL replicate? Study" in text
    assert "rows marked <i>extension</i>: random asking with QDP-HRL's advice total): 0 hold" in text
    assert "Claims on tasks or methods this study did not run" in text and "this profile" not in text


def test_the_aggregates_show_three_decimals_and_name_their_reading():
    from qdp.study.report import aggregates_table
    from qdp.study.words import aggregates_words

    frame = pd.DataFrame({"method": ["td3", "qdp-hrl"], "metric": "IQM", "value": [1.0091, 1.0149],
                          "ci_low": [0.9958, 0.9986], "ci_high": [1.0280, 1.0295], "tasks": "pendulum"})
    text = aggregates_table(frame)
    assert "<th>Method</th><th>IQM [95%]</th></tr>" in text  # a row per method, a column per statistic
    assert "<tr><td>TD3</td><td class='n'>1.009 [0.996, 1.028]</td></tr>" in text
    assert "<td class='n'>1.015 [0.999, 1.030]</td>" in text and "pendulum</td>" not in text
    both = pd.concat([frame, frame.assign(metric="mean", value=[1.0133, 1.0146])])
    assert ("<tr><td>QDP-HRL</td><td class='n'>1.015 [0.999, 1.030]</td><td class='n'>1.015 [0.999, 1.030]</td>"
            "</tr>") in aggregates_table(both)
    assert "<th>Mean [95%]</th>" in aggregates_table(both)
    assert "each seed's last evaluation" in aggregates_words(frame, ["pendulum"])


def test_a_claim_paired_by_seed_has_its_test_said_and_the_others_do_not(tmp_path):
    page = tmp_path / "index.html"
    said = "<b>Paired by seed.</b>"
    for paired in (False, True):
        frame = claims()
        if paired:
            frame.loc[0, "reading"] = "first crossing, paired by seed"
        frame["paired"] = [paired, False, False, False, False]
        build(page, "confirm", ["pendulum"], {}, {}, {"claims": frame}, {}, {"git": "x"})
        text = page.read_text()
        assert (said in text) is paired
        assert ("(for a claim paired by seed, the sign-flip test's)" in text) is paired


def test_a_study_of_one_undecided_claim_is_summed_up_without_empty_counts(tmp_path):
    page = tmp_path / "index.html"
    frame = claims().iloc[[2]]  # one claim, undecided: no count of verdicts that are not there
    build(page, "confirm", ["lunarlander"], {}, {}, {"claims": frame}, {}, {"git": "x"})
    text = page.read_text()
    assert "Of the <b>1</b> claim judged here, <b>0</b> reproduced" in text and "counted:" not in text


def test_the_seeds_caveat_says_how_many_seeds_this_study_judged_on(tmp_path):
    page = tmp_path / "index.html"
    frame = claims()
    frame["seeds"] = [10, 5, 5, 10, 5]  # the replication's shape: 10 on Pendulum, 5 elsewhere
    build(page, "replication", ["pendulum", "lunarlander"], {}, {}, {"claims": frame}, {}, {"git": "x"})
    text = page.read_text()
    assert "at the 5% level, on 5 seeds per method (10 on Pendulum)" in text
    assert "a verdict from 3 seeds per method rests on every seed" not in text  # no claim was judged on 3
    assert "Study <code>replication</code>" in text
    build(page, "ci", ["pendulum"], {}, {}, {"claims": claims()}, {}, {"git": "x"})
    text = page.read_text()
    assert "on 3 seeds per method. With 3 seeds" in text and "a verdict from 3 seeds per method rests on every seed" \
        in text


def test_the_aggregates_name_the_tasks_left_out():
    from qdp.study.words import aggregates_words

    table = pd.DataFrame({"method": ["td3"], "metric": ["IQM"], "value": [0.5], "tasks": ["lunarlander walker2d"]})
    words = aggregates_words(table, ["pendulum", "lunarlander", "walker2d"])
    assert "Left out: Pendulum" in words and "does not beat the random policy" in words
    assert "Left out" not in aggregates_words(table, ["lunarlander", "walker2d"])
    assert "No cross-task aggregate" in aggregates_words(table.iloc[:0], ["pendulum"])


def test_every_per_seed_column_has_a_readable_header():
    from qdp.study.claims import per_seed_metrics
    from qdp.study.html_tables import COLUMNS

    episodes = pd.DataFrame({"method": "phrl", "seed": 0, "episode": [1, 2], "step": [10, 20], "length": 10,
                             "return_raw": [1.0, 2.0], "advice": [1, 0], "queries": 1, "r_episode": 0.0,
                             "switches": [1, 0]})
    evals = pd.DataFrame({"method": ["phrl"], "seed": [0], "step": [20], "return_raw_mean": [2.0]})
    columns = per_seed_metrics(episodes, evals, "lunarlander", 1.5, 0.0, -1.0, 3.0, 1).columns
    assert [c for c in columns if c not in COLUMNS] == []


def test_other_readings_are_grouped_by_verdict_and_a_seed_still_advised_is_said_so():
    from qdp.study.claims_table import _other_readings
    from qdp.study.html_tables import table

    lack = "not enough budget/seeds to say"
    listed = (f"stays above to the end: {lack}; first crossing, in env steps: reproduced; "
              f"first evaluation above it (the agent alone): {lack}")
    assert _other_readings(listed) == ("<i>undecided</i>: stays above to the end; first evaluation above it "
                                       "(the agent alone)<br><i>reproduced</i>: first crossing, in env steps")
    assert _other_readings("") == "—" and _other_readings(float("nan")) == "—"
    summary = pd.DataFrame({"method": ["td3", "phrl", "qdp-hrl"], "advice_total_mean": [0.0, 900.0, 700.0],
                            "last_advice_episode_mean": [0.0, float("nan"), 36.0]})
    cells = re.findall(r"<td[^>]*>([^<]*)</td>", table(summary))
    assert cells[2::3] == ["—", "still advised", "36"]  # NaN after advice: not a bare '—'; TD3 asks nothing
    assert "still advised" not in table(summary.assign(advice_total_mean=float("nan")))
    counted = table(summary.assign(seeds=5, still_advised_seeds=[0, 2, 0]))
    assert re.findall(r"<td[^>]*>([^<]*)</td>", counted)[2::5] == ["—", "still advised on 2 of 5 seeds", "36"]


def test_the_many_claims_caveat_counts_the_family_and_the_nominal_only_verdicts():
    from qdp.study.claims import EARLY, NOMINAL_ONLY
    from qdp.study.words import caveats
    table = pd.DataFrame({"id": ["a", "b", "c", "d", "e"], "task": "pendulum",
                          "source": ["Fig. 4", "Fig. 6", "extension", "extension", "Fig. 5"],
                          "verdict": ["reproduced", "reproduced", "reproduced", "not enough budget/seeds to say",
                                      EARLY],
                          "headline": ["reproduced", NOMINAL_ONLY, "reproduced", "not enough budget/seeds to say",
                                       EARLY],
                          "q_value": [0.01, 0.2, 0.03, 0.5, float("nan")]})
    text = caveats(table)
    assert "The 4 claims judged here are one family" in text  # the early-phase row is not judged
    assert "1 passes its own 5% test but not this rule and reads <i>nominal only</i>" in text
    assert "Many claims" not in caveats(table.iloc[[4]])  # nothing judged: no family to speak of


def test_provenance_says_what_a_cell_computed_with_not_what_it_asked_for():
    from qdp.study.report import provenance
    asked = {"td3": {"hidden_dtype": "bfloat16", "compile": True}, "total_steps": 1000}
    fell_back = {"config": asked, "git": "abc", "versions": {"cpu_capability": "AVX2"},
                 "effective": {"td3.hidden_dtype": "float32", "td3.compile": False}}  # bf16 fell back, no compiler
    old = {"config": asked, "git": "abc"}  # a record from before `effective` was written: its config
    cells = re.findall(r"<td[^>]*>([^<]*)</td>", provenance({"pendulum": {"td3": [fell_back], "phrl": [old]}}, {}))
    assert cells[:8] == ["Pendulum", "TD3", "1", "abc", "AVX2", "float32", "False", "1,000"]
    assert cells[8:] == ["Pendulum", "PHRL", "1", "abc", "not recorded", "bfloat16", "True", "1,000"]


def test_the_reports_claims_are_judged_with_the_studys_bootstrap_seed_and_reps(monkeypatch):
    """compute() hands judge_all the study's `bootstrap_seed` and `bootstrap_reps` (an unseeded judgement would give
    other intervals and Monte Carlo p values on every build: the report would not recompute from its logs)."""
    from test_study import _runs

    from qdp.study import tables
    from qdp.tasks import get_card

    seen, judge_all = [], tables.judge_all

    def recording(claims, per_seed, tasks, reps, seed, *budgets):
        seen.append((reps, seed))
        return judge_all(claims, per_seed, tasks, reps, seed, *budgets)

    monkeypatch.setattr(tables, "judge_all", recording)
    tasks, methods = ["pendulum"], ["td3", "phrl"]
    episodes, evals = _runs(tasks, methods, [0, 1, 2], {"pendulum": {"td3": -1000.0, "phrl": -150.0}})
    claims = [{"id": "s", "task": "pendulum", "source": "", "kind": "more", "metric": "final_score",
               "method": "phrl", "versus": "td3", "text": ""}]
    tables.compute(episodes, evals, {"pendulum": get_card("pendulum")}, {"pendulum": {"expert": {"eval_mean": -150.0}}},
                   {"pendulum": {"mean": -1300.0}}, {"pendulum": 200}, methods, claims, window=3, reps=40, seed=7)
    assert seen == [(40, 7)]


def _later_claims():
    frame = claims().iloc[[0]].copy()
    frame["id"], frame["text"], frame["seeds"] = "pendulum_faster_confirm2", "faster, fresh seeds 20-49", 30
    frame["ours"], frame["ci_low"], frame["ci_high"], frame["paired"] = 9.6, 6.2, 13.0, True
    return frame


def test_a_design_check_is_said_apart_from_the_findings_and_stays_in_the_family(tmp_path):
    """The zoo's headline counted its 'random@X spends X's advice' checks as findings ('3 hold')."""
    page = tmp_path / "index.html"
    frame = claims()
    frame["source"] = "extension"
    frame = frame[frame["task"] == "pendulum"].reset_index(drop=True)
    frame.loc[len(frame)] = frame.loc[0].copy()
    frame.loc[len(frame) - 1, ["id", "text", "kind", "metric"]] = ["spends", "random@x spends x's advice", "close",
                                                                    "advice_total"]
    frame["check"] = [False, False, False, True]
    build(page, "zoo", ["pendulum"], {}, {}, {"claims": frame}, {}, {"git": "x", "config": {"title": "Which?"}})
    text = page.read_text()
    assert "its 3 claims and 1 design check are its own" in text
    assert "<b>holds</b>: pendulum_faster; <b>does not hold</b>: fewer_pendulum;" in text  # the check is not listed
    assert ("<b>1</b> hold and <b>1</b> do not hold under the false-discovery rule (Benjamini-Hochberg q ≤ 0.05 "
            "over all 4 claims the study judged, its design checks too)") in text
    assert "Design checks (what the comparisons rest on" in text and "<b>1 of 1</b> hold at their own 5% test" in text
    assert "design check (not a finding)" in text and "<dt>design check</dt>" in text
    build(page, "zoo", ["pendulum"], {}, {}, {"claims": frame.drop(columns="check")}, {}, {"git": "x"})
    assert "Design checks" not in page.read_text() and "<dt>design check</dt>" not in page.read_text()


def test_a_claims_check_key_is_true_or_false(tmp_path):
    from qdp.study.claims import load_claims

    path = tmp_path / "claims.yaml"
    path.write_text("- {id: a, task: pendulum, source: extension, kind: close, metric: advice_total, method: x, "
                    "versus: y, tolerance: 0.1, text: t, check: yes please}\n")
    with pytest.raises(ValueError, match="'check' is true or false"):
        load_claims(path)


def test_a_claim_re_tested_by_a_later_study_shows_its_verdict_beside_this_studys_own(tmp_path):
    from qdp.study.claims_table import follow_up_rows

    page, frame = tmp_path / "index.html", claims()
    frame.loc[0, "verdict"] = "not enough budget/seeds to say"
    later = follow_up_rows({"pendulum_faster": ["confirm2/pendulum_faster_confirm2"]}, frame,
                           {"confirm2": _later_claims()})
    build(page, "replication", ["pendulum"], {}, {}, {"claims": frame}, {}, {"git": "x"}, later=later)
    text = page.read_text()
    said = ("<a href='../confirm2/index.html#claims' title='faster, fresh seeds 20-49'>confirm2</a>: reproduced "
            "on 30 seeds, paired by seed: Δ 9.6 [6.2, 13.0] (95%)")
    assert f"<i>Re-tested since</i> by later studies on fresh seeds, each with its own report (the counts are this " \
           f"study's): pendulum_faster: undecided here; {said}.</li>" in text  # the summary's Pendulum item
    assert f"<small>re-tested in {said}</small>" in text  # and the claims table's row
    from qdp.study.claims_table import _follow_up
    shaky = _later_claims().iloc[0].copy()
    shaky["robust"] = False  # decided on its primary reading only: cited with that qualifier
    assert "paired by seed (its primary reading; not every reading agrees): Δ 9.6" in _follow_up("confirm2", shaky)
    assert "Of the <b>3</b> claims judged here, <b>0</b> reproduced" in text  # its own counts stay
    build(page, "replication", ["pendulum"], {}, {}, {"claims": frame}, {}, {"git": "x"})
    assert "re-tested" not in page.read_text().lower()


def test_a_follow_up_that_points_at_nothing_is_named():
    import pytest

    from qdp.study.claims_table import follow_up_rows

    later = {"confirm2": _later_claims()}
    with pytest.raises(ValueError, match="this study has no claim 'pendulum_fastr'"):
        follow_up_rows({"pendulum_fastr": ["confirm2/pendulum_faster_confirm2"]}, claims(), later)
    with pytest.raises(ValueError, match="reports/confirm3/tables/claims.csv was not read"):
        follow_up_rows({"pendulum_faster": ["confirm3/pendulum_faster_confirm2"]}, claims(), later)
    with pytest.raises(ValueError, match="no claim 'pendulum_faster_confirm' .its claims: pendulum_faster_confirm2"):
        follow_up_rows({"pendulum_faster": ["confirm2/pendulum_faster_confirm"]}, claims(), later)


def test_the_frontier_in_numbers_gives_intervals_and_the_difference_from_td3_seed_by_seed(tmp_path):
    from qdp.study.report import frontier_numbers

    per_seed = pd.DataFrame({
        "task": "pendulum", "seed": [0, 1, 2] * 3, "method": ["td3"] * 3 + ["qdp-hrl"] * 3 + ["risk"] * 3,
        "advice_total": [0, 0, 0, 10, 20, 30, 5, 5, 5], "switches_total": [0, 0, 0, 4, 5, 6, 1, 2, 3],
        "final_score_train": [0.5, 0.6, 0.7, 0.6, 0.8, 1.0, 0.6, 0.7, 0.8],
        "final_score_last3": [0.4, 0.5, 0.6, 0.4, 0.5, 0.6, 0.3, 0.4, 0.5],
        "final_advice_share": [0, 0, 0, 0.05, 0.1, 0.075, 0.2, 0.2, 0.2]})
    text = frontier_numbers(per_seed, "pendulum")
    # qdp-hrl: differences 0.1, 0.2, 0.3 (sd 0.1): t(0.975, 2) = 4.303 gives ±0.248; advice 20 ± 24.8; the expert
    # flew 5-10% of its last 10% of training steps; alone it ends where TD3 does on every seed (every column but the
    # method's aligns as numbers)
    assert ("<tr><td>QDP-HRL</td><td class='n'>3</td><td class='n'>20 [-5, 45]</td><td class='n'>5</td>"
            "<td class='n'>5%–10%</td><td class='n'>0.800 [0.303, 1.297]</td><td class='n'>+0.200 [-0.048, +0.448]"
            "</td><td class='n'>0.000</td></tr>") in text
    # risk: the same 0.1 above TD3 on every seed in training, 0.1 below it alone: no spread, no interval to give
    assert ("<td class='n'>5</td><td class='n'>2</td><td class='n'>20%</td><td class='n'>0.700 [0.452, 0.948]</td>"
            "<td class='n'>+0.100</td><td class='n'>-0.100</td></tr>") in text
    assert ("<tr><td>TD3</td><td class='n'>3</td><td class='n'>0</td><td class='n'>0</td><td class='n'>0%</td>"
            "<td class='n'>0.600 [0.352, 0.848]</td><td class='n'>—</td><td class='n'>—</td>") in text
    older = frontier_numbers(per_seed.drop(columns=["final_score_last3", "final_advice_share"]), "pendulum")
    assert "<td class='n'>+0.100</td><td class='n'>—</td></tr>" in older  # tables from before these columns
    assert frontier_numbers(per_seed, "lunarlander") == "" and frontier_numbers(None, "pendulum") == ""
    # a paired difference that rounds to zero has no sign (not "-0.000"), nor a bound that does
    near = per_seed.assign(final_score_train=[0.5, 0.6, 0.7, 0.4996, 0.6, 0.7, 0.5, 0.6, 0.7])
    assert "<td class='n'>0.000 [-0.001, 0.000]</td><td class='n'>0.000</td></tr>" in frontier_numbers(near,
                                                                                                     "pendulum")
    page = tmp_path / "index.html"
    build(page, "zoo", ["pendulum"], {}, {}, {"claims": claims(), "per_seed": per_seed}, {}, {"git": "x"})
    assert "<summary>The frontier in numbers</summary>" in page.read_text()


def test_a_figure_is_shown_at_the_size_it_was_drawn(tmp_path):
    """Its points are the page's: a 6-inch figure shown in half the page put 9-point legends at ~5 points. Two
    half-page figures fill a row (with the grid's gap), a wider one is shown at its width, none above the page's."""
    from qdp.study.figures import HALF, WIDE
    from qdp.study.layout import DPI
    from qdp.study.report import PAGE_PX, shown_width

    figs = {f"pendulum_{kind}": png_header(tmp_path / f"{kind}.png", px)
            for kind, px in (("reward", int(HALF * DPI)), ("frontier", int(9.7 * DPI)), ("success", 4000))}
    page = tmp_path / "index.html"
    build(page, "zoo", ["pendulum"], figs, {}, {"claims": claims()}, {}, {"git": "x"})
    widths = dict(re.findall(r"<figure id='fig-pendulum-(\w+)' style='width:([\d.]+)%'>", page.read_text()))
    assert widths == {"reward": "47.0", "frontier": "84.5", "success": "100.0"}
    widest = png_header(tmp_path / "h.png", int((PAGE_PX - 10) / 2 / 96 * DPI))  # a half-page figure (test_analysis)
    assert 2 * shown_width(widest.read_bytes()) * PAGE_PX / 100 + 10 <= PAGE_PX  # two and the 10 px gap: a row
    assert WIDE * 96 <= PAGE_PX
    (tmp_path / "bad.png").write_bytes(b"png")
    with pytest.raises(ValueError, match="not a PNG"):
        shown_width((tmp_path / "bad.png").read_bytes())


def test_the_seeds_a_verdict_rests_on_are_grouped_by_method_for_the_reader():
    from qdp.study.claims_table import seeds_out_words

    raw = ("falls without random@qdp-hrl seed 0, random@qdp-hrl seed 1, random@qdp-hrl seed 2, random@qdp-hrl seed 4, "
           "qdp-hrl seed 1, qdp-hrl seed 2, qdp-hrl seed 9")
    assert seeds_out_words(raw) == ("falls when any of these 7 is left out: random@qdp-hrl seeds 0–2, 4; "
                                    "QDP-HRL seeds 1, 2, 9")
    assert seeds_out_words("falls without novelty seed 2, novelty seed 4") == (
        "falls when any of these 2 is left out: novelty seeds 2, 4")
    for same in ("falls without novelty seed 2", "holds", "untestable at 3 seeds"):
        assert seeds_out_words(same) == same


def test_a_study_of_a_task_the_paper_never_ran_gets_no_paper_boilerplate(tmp_path):
    """A Hopper-style study (issue 60): the paper's claims file does not apply; its own claims, if any, are its own."""
    page = tmp_path / "index.html"
    summary = pd.DataFrame({"task": ["hopper"] * 2, "method": ["td3", "aim-hrl"], "seeds": [2, 2],
                            "final_return_mean": [812.0, 905.0]})
    per_seed = pd.DataFrame({"task": ["hopper"] * 4, "method": ["td3", "td3", "aim-hrl", "aim-hrl"],
                             "seed": [0, 1, 0, 1], "steps": [50_000] * 4, "final_return": [800.0, 824, 900, 910]})
    paper = claims().assign(verdict="not run in this profile")  # the default claims file: none is about Hopper
    config = {"methods": ["td3", "aim-hrl"], "claims": "analysis/reference/paper_claims.yaml"}
    build(page, "hopper", ["hopper"], {}, {}, {"claims": paper, "summary": summary, "per_seed": per_seed}, {},
          {"git": "x", "config": config})
    text = page.read_text()
    assert "<h1>TD3 and AIM-HRL on hopper Study <code>hopper</code></h1>" in text
    assert "This study judges no claims" in text and "claims:" in text
    for boilerplate in ("Does QDP-HRL replicate", "Luo et al.", "did not run", "not run", "seeds per method",
                        "shorter than the paper", "The paper's claims here"):
        assert boilerplate not in text, boilerplate
    own = claims()[lambda f: f["task"] == "pendulum"].head(2).assign(task="hopper", source="extension")
    build(page, "hopper", ["hopper"], {}, {}, {"claims": own, "summary": summary, "per_seed": per_seed}, {},
          {"git": "x", "config": {**config, "claims": "hopper_claims.yaml",
                                  "extensions": "random asking with QDP-HRL's advice total"}})
    text = page.read_text()
    assert "It checks none of the paper's claims: its 2 claims are its own; <i>holds</i> means" in text
    assert "marked <i>extension</i>" not in text and "Luo et al." not in text and "shorter than the paper" not in text
    assert "<h1>TD3 and AIM-HRL on hopper Study" in text and ">holds</span>" in text
