"""Curves and summaries from logs, on hand-made tables; figures render from them."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from qdp.engine.runlog import EPISODE_COLUMNS
from qdp.study.runs import (
    LogError,
    last_advice_episode,
    mean_ci,
    moving_average,
    read_episodes,
    read_runs,
    success_rates,
    summary,
)


def episodes(method, seed, returns, advice):
    n = len(returns)
    table = pd.DataFrame({c: 0 for c in EPISODE_COLUMNS}, index=range(n))
    table["episode"] = range(1, n + 1)
    table["step"] = np.arange(1, n + 1) * 10
    table["length"] = 10
    table["return"] = table["return_raw"] = returns
    table["success"] = (np.asarray(returns) > 0).astype(int)
    table["advice"] = advice
    table["advice_cumulative"] = np.cumsum(advice)
    return table.assign(method=method, seed=seed)


def test_moving_average_trailing_window():
    np.testing.assert_allclose(moving_average(np.array([1.0, 3.0, 5.0, 7.0]), 2), [1.0, 2.0, 4.0, 6.0])


def test_mean_ci_over_seeds():
    mean, lo, hi = mean_ci(np.array([[1.0, 3.0], [2.0, np.nan]]))
    np.testing.assert_allclose(mean, [2.0, 2.0])
    half = 1.96 * np.std([1.0, 3.0], ddof=1) / np.sqrt(2)
    np.testing.assert_allclose([lo[0], hi[0]], [2.0 - half, 2.0 + half])
    assert lo[1] == hi[1] == 2.0  # one seed: no width


def test_success_rates_and_summary():
    table = pd.concat([episodes("td3", 0, [-1, 1, 1, 1], [0, 0, 0, 0]),
                       episodes("td3", 1, [-1, -1, 1, 1], [0, 0, 0, 0]),
                       episodes("qdp-hrl", 0, [1, 1, 1, 1], [5, 2, 0, 0])])
    rates = success_rates(table).set_index(["method", "seed"])["success_rate"]
    assert rates[("td3", 0)] == 0.75 and rates[("td3", 1)] == 0.5
    s = summary(table, window=2).set_index("method")
    assert s.loc["qdp-hrl", "advice_total_mean"] == 7 and s.loc["qdp-hrl", "last_advice_episode_mean"] == 2
    assert s.loc["td3", "final_return_mean"] == 1.0 and s.loc["td3", "seeds"] == 2


def test_summary_last_advice_is_unknown_while_any_seed_is_still_advised():
    # seed 1 is advised in its last episode: the method's last advised episode is unknown, as in claims
    table = pd.concat([episodes("phrl", 0, [1, 1, 1, 1], [5, 2, 0, 0]),
                       episodes("phrl", 1, [1, 1, 1, 1], [5, 2, 0, 1])])
    s = summary(table, window=2).set_index("method")
    assert np.isnan(s.loc["phrl", "last_advice_episode_mean"]) and s.loc["phrl", "still_advised_seeds"] == 1
    assert last_advice_episode(np.arange(1, 5), np.array([5, 2, 0, 0])) == 2
    assert last_advice_episode(np.arange(1, 5), np.zeros(4)) == 0


def test_missing_log_and_missing_columns_are_named(tmp_path):
    with pytest.raises(LogError, match="missing log .*nope.csv"):
        read_episodes(tmp_path / "nope.csv", "td3", 0)
    bad = tmp_path / "episodes.csv"
    bad.write_text("episode,step\n1,10\n")
    with pytest.raises(LogError, match="lacks columns: length"):
        read_episodes(bad, "td3", 0)
    with pytest.raises(LogError, match="expected 2 logs"):
        read_runs([str(bad)], ["td3"], [0, 1])


def test_figures_render(tmp_path):
    from qdp.study.figures import plot_return_vs_advice, plot_reward, plot_success, plot_suggestions

    table = pd.concat([episodes("td3", s, [-1, 1, 1], [0, 0, 0]) for s in (0, 1)]
                      + [episodes("qdp-hrl", s, [1, 1, 1], [3, 1, 0]) for s in (0, 1)])
    experts = {"expert": {"eval_mean": 2.0}, "subexpert": {"eval_mean": 1.0}}
    for name, draw in {"r.png": lambda p: plot_reward(table, "t", p, experts, window=2),
                       "rs.png": lambda p: plot_reward(table, "t", p, experts, x="step", window=2),
                       "s.png": lambda p: plot_success(table, "t", p),
                       "g.png": lambda p: plot_suggestions(table, "t", p),
                       "a.png": lambda p: plot_return_vs_advice(table, "t", p, window=2)}.items():
        draw(tmp_path / name)
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"


def test_an_expert_far_above_the_curves_is_a_legend_entry_not_a_squeezed_axis(tmp_path, monkeypatch):
    from qdp.study import figures

    drawn = []
    monkeypatch.setattr(figures, "_save", lambda fig, path: drawn.append(fig))
    table = pd.concat([episodes("td3", s, [-1, 1, 1], [0, 0, 0]) for s in (0, 1)])
    figures.plot_reward(table, "t", tmp_path / "r.png", {"expert": {"eval_mean": 4048.0},
                                                         "subexpert": {"eval_mean": 0.5}}, window=2)
    ax, cell = drawn[0].axes
    labels = [text.get_text() for text in cell.get_legend().get_texts()]  # the legend, in the cell under the axes
    assert "expert: 4,048 (above the axis)" in labels and "sub-optimal expert" in labels  # the one inside: a line
    assert ax.get_ylim()[1] < 10 and not ax.texts  # the axis fits the curves; no note under the legend


def test_the_reward_figures_against_episodes_and_env_steps_have_titles_that_tell_them_apart(tmp_path, monkeypatch):
    from qdp.study import figures

    drawn = []
    monkeypatch.setattr(figures, "_save", lambda fig, path: drawn.append(fig))
    table = pd.concat([episodes("td3", s, [-1, 1, 1], [0, 0, 0]) for s in (0, 1)])
    for x in ("episode", "step"):
        figures.plot_reward(table, "pendulum", tmp_path / "r.png", window=2, x=x)
    titles = [fig._suptitle.get_text() for fig in drawn]
    assert titles == ["Pendulum: reward (mean and 95% CI over 2 seeds each)",
                      "Pendulum: reward against env steps (mean and 95% CI over 2 seeds each)"]


ZOO = ["td3", "qdp-hrl", "qdp-cap-low", "qdp-cap-high", "random-p02", "random-p07", "random-p20", "novelty", "risk",
       "hysteresis", "always", "random@qdp-hrl", "random@novelty", "random@risk", "random@hysteresis"]
ZOO_FAMILIES = {"td3": "no advice", "qdp-hrl": "qdp", "qdp-cap-low": "qdp", "qdp-cap-high": "qdp",
                "novelty": "novelty", "risk": "risk", "hysteresis": "hysteresis", "always": "always"} | {
                    m: "random" for m in ZOO[4:7] + ZOO[11:]}
ZOO_MATCHED = {m: m.split("@")[1] for m in ZOO if "@" in m}


def test_a_study_of_many_methods_is_drawn_as_small_multiples_of_whole_rule_families():
    from qdp.study.layout import figure_panels

    assert figure_panels(ZOO, ZOO_FAMILIES, ZOO_MATCHED) == [
        ("qdp, random", ["td3", "qdp-hrl", "qdp-cap-low", "qdp-cap-high", "random-p02", "random-p07", "random-p20",
                         "random@qdp-hrl"]),  # random@X is drawn beside X: its family is X's
        ("novelty, risk, hysteresis", ["td3", "qdp-hrl", "novelty", "risk", "hysteresis", "random@novelty",
                                       "random@risk", "random@hysteresis"]),
        ("always", ["td3", "qdp-hrl", "always"])]
    replication = ["td3", "qdp-hrl", "phrl", "qdp-subhrl", "phrl-matched"]
    assert figure_panels(replication, {}, {"phrl-matched": "qdp-hrl"}) == [("", replication)]  # 8 at most: one
    many = [f"r{i}" for i in range(9)]  # one family too large for a panel: cut in order, no reference to add
    assert figure_panels(many, {m: "random" for m in many}, {}) == [("random", many[:8]), ("random", many[8:])]


def test_a_method_keeps_its_line_and_a_budget_matched_variant_takes_its_target_s_shade():
    from qdp.study.layout import COLOURS, LIGHT, method_lines

    lines = method_lines(ZOO, ZOO_MATCHED)
    assert lines["td3"] == (COLOURS[0], "-") and lines["qdp-hrl"] == (COLOURS[1], "-")  # the paper's, fixed
    assert lines["random@novelty"] == (LIGHT[COLOURS.index(lines["novelty"][0])], "--")
    assert lines["random@qdp-hrl"] == (LIGHT[1], "--")
    assert len(set(lines.values())) == len(ZOO)  # no two methods of the study share a line
    assert [lines[m][1] for m in ZOO[:10]] == ["-"] * 10  # the ten colours go to unmatched methods first
    assert method_lines(["phrl", "x"])["phrl"] == method_lines(["td3", "qdp-hrl", "phrl"])["phrl"] == (COLOURS[2], "-")
    assert method_lines(["td3", "x"])["x"] == (COLOURS[1], "-")  # a colour no method of the study has is free
    assert len(set(method_lines([f"m{i}" for i in range(20)]).values())) == 20
    # a variant matched to a method that itself took a shade (the 11th unmatched) gets a shade of its own
    eleven = [f"m{i}" for i in range(11)]
    lines = method_lines(eleven + ["m10@"], {"m10@": "m10"})
    assert lines["m10"][0] in LIGHT and lines["m10@"][0] in LIGHT and lines["m10@"] != lines["m10"]


def _drawn(monkeypatch):
    """Figures drawn from here on, kept open (and saved for real, so their drawn size can be read)."""
    from qdp.study import figures

    drawn = []

    def keep(fig, path):
        drawn.append((fig, path))
        fig.savefig(path, dpi=figures.DPI, bbox_inches="tight")

    monkeypatch.setattr(figures, "_save", keep)
    return drawn


def test_figures_keep_to_eight_lines_a_panel_legends_at_nine_points_and_the_page_s_width(tmp_path, monkeypatch):
    """Drawn at the size the report shows them (a point a point): a 15-method study's figures are small multiples
    of at most 8 method lines each, their legends 9 points and under the axes, a half-page figure at most half the
    page less the grid's gap wide (two a row) and a whole-page one at most the page's width."""
    import struct

    from qdp.study import figures
    from qdp.study.layout import figure_plan
    from qdp.study.report import PAGE_PX

    drawn = _drawn(monkeypatch)
    for methods, families, matched in ((ZOO, ZOO_FAMILIES, ZOO_MATCHED),
                                       (["td3", "qdp-hrl", "phrl", "qdp-subhrl", "phrl-matched"], {}, {})):
        plan = figure_plan(methods, families, matched)
        table = pd.concat([episodes(m, s, [-1, 1, 1, 2], [i % 3, 1, 0, 0]) for i, m in enumerate(methods)
                           for s in (0, 1)])
        experts = {"expert": {"eval_mean": 2.0}, "subexpert": {"eval_mean": 1.0}}
        figures.plot_reward(table, "lunarlander", tmp_path / "r.png", experts, window=2, plan=plan)
        figures.plot_suggestions(table, "lunarlander", tmp_path / "g.png", plan=plan)
        figures.plot_return_vs_advice(table, "lunarlander", tmp_path / "a.png", window=2, plan=plan)
        figures.plot_success(table, "lunarlander", tmp_path / "s.png", plan=plan)
        profile = {m: [1.0, 0.5] for m in methods}
        figures.plot_performance_profile(profile, [0.0, 1.0], tmp_path / "p.png", plan=plan)
        curves = pd.DataFrame([{"method": m, "step": x, "value": 0.5, "ci_low": 0.4, "ci_high": 0.6}
                               for m in methods for x in (0.5, 1.0)])
        figures.plot_sample_efficiency(curves, tmp_path / "e.png", plan=plan)
        per_seed = pd.DataFrame({"method": methods, "advice_total": range(len(methods)),
                                 "final_score_train": 0.5, "final_score_last3": 0.4})
        figures.plot_final_scores(per_seed, "lunarlander", tmp_path / "f.png",
                                  [("last 10%", "final_score_train"), ("last 3", "final_score_last3")], plan)
        figures.plot_frontier(per_seed, "lunarlander", tmp_path / "n.png", families, plan)
    assert len(drawn) == 16
    for fig, path in drawn:
        for ax in fig.axes:
            methods = [line for line in ax.get_lines()  # the expert levels are references, not methods
                       if not line.get_label().startswith(("expert", "sub-optimal expert", "_"))]
            assert len(methods) <= 8, (path.name, [line.get_label() for line in methods])
            legend = ax.get_legend()
            assert legend is None or min(t.get_fontsize() for t in legend.get_texts()) >= 9, path.name
        for legend in fig.legends:
            assert min(t.get_fontsize() for t in legend.get_texts()) >= 9, path.name
        inches = struct.unpack(">I", path.read_bytes()[16:20])[0] / figures.DPI
        assert inches <= PAGE_PX / 96, (path.name, inches)
        half = fig.get_figwidth() == figures.HALF
        assert not half or inches <= (PAGE_PX - 10) / 2 / 96, (path.name, inches)
    reward = drawn[0][0]
    assert [ax.get_title() for ax in reward.axes if ax.get_title()] == ["qdp, random", "novelty, risk, hysteresis",
                                                                        "always"]
    assert "LunarLander" in reward.texts[0].get_text() and "2 seeds each" in reward.texts[0].get_text()
    colours = {line.get_label(): line.get_color() for ax in reward.axes for line in ax.get_lines()}
    assert colours["TD3"] == "#1f77b4" and colours["random@novelty"] != colours["novelty"]
    success = next(fig for fig, path in drawn[16 // 2:] if path.name == "s.png")  # the paper's methods' study
    medians = [line.get_color() for line in success.axes[0].get_lines() if line.get_linewidth() == 2]
    paper = figure_plan(["td3", "qdp-hrl", "phrl", "qdp-subhrl", "phrl-matched"])
    assert medians == [paper.line(m)["color"] for m in ["td3", "qdp-hrl", "phrl", "qdp-subhrl", "phrl-matched"]]
    assert medians[0] != medians[1] == "#ff7f0e"  # each its method's colour; matplotlib's orange only QDP-HRL's


def test_a_figure_with_nothing_to_draw_says_why(tmp_path, monkeypatch):
    from qdp.study import figures

    drawn = _drawn(monkeypatch)
    table = pd.concat([episodes("td3", s, [-1, 1, 1], [0, 0, 0]) for s in (0, 1)])
    figures.plot_return_vs_advice(table, "pendulum", tmp_path / "a.png", window=2)
    figures.plot_performance_profile({}, [0.0, 1.0], tmp_path / "p.png")
    figures.plot_sample_efficiency(pd.DataFrame(columns=["method", "step", "value", "ci_low", "ci_high"]),
                                   tmp_path / "e.png")
    said = [" ".join(t.get_text() for t in fig.axes[0].texts) for fig, _ in drawn]
    assert said == ["no method gave advice: no return against advice to draw"] + [
        "no task's expert beats the random policy:\nno expert-normalised scores"] * 2
    assert not any(fig.axes[0].axison for fig, _ in drawn)


def test_the_frontier_draws_a_rule_with_another_advisor_as_its_own_curve(tmp_path, monkeypatch):
    import matplotlib.colors

    from qdp.study import figures
    from qdp.study.layout import figure_plan, query_family

    assert query_family("qdp", "expert") == "qdp" and query_family("qdp", "subexpert") == "qdp, sub-optimal expert"
    assert query_family("bernoulli", "scripted") == "random, scripted"
    assert query_family("never", "expert") == "no advice"  # the gates' names in words
    drawn = []
    monkeypatch.setattr(figures, "_save", lambda fig, path: drawn.append(fig))
    per_seed = pd.DataFrame({"method": ["qdp-hrl", "qdp-hrl", "qdp-subhrl", "phrl", "phrl-matched", "risk"],
                             "advice_total": [10.0, 12.0, 11.0, 30.0, 11.0, 20.0],
                             "final_score_train": [0.5, 0.7, 0.2, 0.4, 0.5, 0.6]})
    gates = {"qdp-hrl": "qdp", "qdp-subhrl": "qdp, sub-optimal expert", "phrl": "random",
             "phrl-matched": "random", "risk": "risk"}
    figures.plot_frontier(per_seed, "t", tmp_path / "f.png", gates)
    ax = drawn[0].axes[0]
    labels = [text.get_text() for text in ax.get_legend().get_texts()]
    assert labels == ["qdp (QDP-HRL)", "qdp, sub-optimal expert (QDP-subHRL)", "random (PHRL (matched), PHRL)",
                      "risk"]  # a rule's one method of its own name: not 'risk (risk)'
    assert [len(line.get_xdata()) for line in ax.get_lines()] == [1, 1, 2, 1]  # only one rule's two budgets joined
    assert sorted(text.get_text() for text in ax.texts) == ["PHRL", "PHRL (matched)"]  # a curve's points named
    plan = figure_plan(per_seed["method"])
    named = {text.get_text(): text.get_color() for text in ax.texts}  # each method in its own colour, as everywhere
    assert named == {"PHRL": plan.line("phrl")["color"], "PHRL (matched)": plan.line("phrl-matched")["color"]}
    own = [c for coll in ax.collections if len(coll.get_offsets()) == 1 and coll.get_sizes()[0] == 36
           for c in coll.get_facecolors()]
    assert len(own) == 1 and matplotlib.colors.to_hex(own[0]) == plan.line("phrl-matched")["color"]
    light = figures._ink("#dbdb8d")  # a budget-matched variant's light shade: its name darker, in its hue
    assert max(light) < 0.5 and light == tuple(0.55 * v for v in matplotlib.colors.to_rgb("#dbdb8d"))
    # two budgets at one point: their names take different places, not one over the other
    figures.plot_frontier(per_seed.assign(advice_total=11.0, final_score_train=0.5), "t", tmp_path / "g.png", gates)
    assert len({text.xyann for text in drawn[1].axes[0].texts}) == 2


def test_the_frontier_s_advice_axis_is_logarithmic_where_budgets_span_more_than_a_decade(tmp_path, monkeypatch):
    from qdp.study import figures

    drawn = []
    monkeypatch.setattr(figures, "_save", lambda fig, path: drawn.append(fig))
    gates = {"td3": "td3", "qdp-hrl": "qdp", "always": "always"}
    wide = pd.DataFrame({"method": ["td3", "qdp-hrl", "qdp-hrl", "always"],
                         "advice_total": [0.0, 1587.0, 7000.0, 75363.0], "final_score_train": [0.5, 0.6, 0.7, 0.9]})
    figures.plot_frontier(wide, "t", tmp_path / "w.png", gates)
    ax = drawn[0].axes[0]
    assert ax.get_xscale() == "symlog" and ax.xaxis.get_transform().linthresh == 1000  # 10^floor(log10 1587)
    assert list(ax.xaxis.get_majorticklocs()) == [0, 1000, 10000]  # none between 0 and where the log part starts
    assert "log scale above 1,000" in ax.get_xlabel()
    narrow = wide[wide["method"] != "always"].assign(advice_total=[0.0, 1587.0, 7000.0])
    figures.plot_frontier(narrow, "t", tmp_path / "n.png", gates)
    assert drawn[1].axes[0].get_xscale() == "linear" and "log" not in drawn[1].axes[0].get_xlabel()


def test_the_frontier_draws_the_agent_alone_under_the_training_reading_where_seeds_were_evaluated(tmp_path,
                                                                                                   monkeypatch):
    # where the return gate is open to the end (LunarLander at 100k), the training episodes' return includes the
    # steps the expert flew: the evaluations' panel shows what the agent learned, on the same advice axis
    from qdp.study import figures

    drawn = []
    monkeypatch.setattr(figures, "_save", lambda fig, path: drawn.append(fig))
    gates = {"td3": "td3", "always": "always", "phrl": "random", "phrl-matched": "random"}
    per_seed = pd.DataFrame({"method": ["td3", "always", "phrl", "phrl-matched"],
                             "advice_total": [0.0, 900.0, 100.0, 300.0], "final_score_train": [0.1, 0.9, 0.2, 0.3],
                             "final_score_last3": [0.15, 0.05, 0.25, 0.35]})
    figures.plot_frontier(per_seed, "t", tmp_path / "f.png", gates)
    top, bottom = drawn[0].axes
    assert "training" in top.get_ylabel() and "agent alone" in bottom.get_ylabel()
    assert [list(line.get_ydata()) for line in bottom.get_lines()] == [[0.15], [0.05], [0.25, 0.35]]
    assert bottom.get_legend() is None and top.get_legend() is not None  # one legend, beside the top panel
    assert top.get_shared_x_axes().joined(top, bottom) and bottom.get_xlabel().startswith("advice spent")
    assert sorted(t.get_text() for t in bottom.texts) == ["PHRL", "PHRL (matched)"]  # named in each panel
    figures.plot_frontier(per_seed.assign(final_score_last3=float("nan")), "t", tmp_path / "g.png", gates)
    assert len(drawn[1].axes) == 1  # never evaluated: the training reading alone


def test_a_segment_crosses_a_box_only_where_it_passes_through_it():
    from qdp.study.figures import _crosses

    box = (0, 0, 10, 10)
    assert _crosses(box, (-5, 5), (15, 5)) and _crosses(box, (5, 5), (5, 5))  # straight through; a point inside
    assert _crosses(box, (-5, 8), (8, -5))  # cuts the lower left corner (through (0, 3) and (3, 0))
    assert not _crosses(box, (-5, 4), (4, -5))  # passes the corner outside it (x + y = -1)
    assert not _crosses(box, (-5, -5), (-1, 20)) and not _crosses(box, (11, 11), (20, 20))  # beside it; beyond its end
    assert not _crosses(box, (12, 5), (12, 5)) and _crosses(box, (10, 10), (10, 10))  # a point outside; on a corner


def test_a_point_s_name_moves_off_a_curve_that_runs_under_it(monkeypatch):
    import matplotlib.pyplot as plt

    from qdp.study import figures

    def name_with(curves):
        fig, ax = plt.subplots(figsize=(4, 4))
        ax.set_xlim(-1, 1)
        ax.set_ylim(-1, 1)
        scale = fig.dpi / 72  # a line 5 points under the point, where its name would go
        below = ax.transData.inverted().transform(ax.transData.transform((0, 0)) - (0, 5 * scale))[1]
        figures._name_points(ax, [("qdp-hrl", 0.0, 0.0, "C0")], [[(-1, below), (1, below)]] if curves else [])
        (text,) = ax.texts
        plt.close(fig)
        return text.get_text(), text.xyann

    assert name_with(curves=False) == ("QDP-HRL", (0, -10))  # under the point, the first slot
    assert name_with(curves=True) == ("QDP-HRL", (0, 6))  # over it, clear of the line


def test_crowded_names_do_not_cover_each_other_and_a_far_one_has_a_line_to_its_point():
    """Seven long names on points a few points apart (the zoo's Pendulum frontier): each drawn box, measured as drawn,
    clear of every other; a name placed past the second step away has a thin line back to its point."""
    import matplotlib.pyplot as plt
    from matplotlib.text import Text

    from qdp.study import figures

    fig, ax = plt.subplots(figsize=(5, 3))
    ax.set_xlim(0, 100)
    ax.set_ylim(0, 10)
    names = ["random@hysteresis", "random@qdp-hrl", "qdp-hrl", "random@novelty", "random@risk", "random-p07",
             "random-p20"]
    figures._name_points(ax, [(n, 50 + 2 * i, 5.0, "C0") for i, n in enumerate(names)])
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [Text.get_window_extent(t, renderer).expanded(1, 1).padded(-1) for t in ax.texts]  # the text, not its line;
    plt.close(fig)                                                                           # less a pixel of outline
    assert len(boxes) == len(names)
    overlaps = [(a.get_text(), b.get_text()) for i, (a, p) in enumerate(zip(ax.texts, boxes))
                for b, q in list(zip(ax.texts, boxes))[i + 1:] if p.overlaps(q)]
    assert overlaps == []
    for text in ax.texts:
        far = abs(text.xyann[1]) > 22 or (text.xyann[0] != 0 and abs(text.xyann[1]) > 6)
        assert (text.arrow_patch is not None) == far, text.get_text()
    assert any(text.arrow_patch is not None for text in ax.texts)  # seven names do crowd past the near slots


def test_summary_final_return_is_the_trailing_average_of_the_raw_return():
    """final_return = the mean raw return of the last `window` episodes: not the last episode (40), not the mean of
    all (17.5), not the shaped return (here the raw one negated)."""
    table = episodes("td3", 0, [0.0, 10.0, 20.0, 40.0], [0, 0, 0, 0])
    table["return"] = -table["return_raw"]
    s = summary(table, window=3).set_index("method")
    assert s.loc["td3", "final_return_mean"] == pytest.approx(70.0 / 3)
    assert summary(table, window=1).set_index("method").loc["td3", "final_return_mean"] == 40.0


def test_a_log_that_is_not_text_is_named(tmp_path):
    path = tmp_path / "episodes.csv"
    path.write_bytes(b"\xff\xfe\x00\x81garbage\n")
    with pytest.raises(LogError, match=r"episodes.csv is not a readable CSV file \(UnicodeDecodeError\): damaged\?$"):
        read_episodes(path, "td3", 0)


def test_a_log_names_every_missing_column_and_an_empty_one_says_so(tmp_path):
    from qdp.engine.runlog import EVAL_COLUMNS

    bad = tmp_path / "episodes.csv"
    bad.write_text("episode,step,return\n1,10,0.0\n")
    with pytest.raises(LogError, match=r"lacks columns: length, return_raw,"):
        read_episodes(bad, "td3", 0)
    empty = tmp_path / "empty.csv"
    empty.write_text(",".join(c for c in EPISODE_COLUMNS if c != "switches") + "\n")
    with pytest.raises(LogError, match=r"^log .*empty.csv has no episodes$"):
        read_episodes(empty, "td3", 0)
    # a log recorded before `switches` existed reads it as unknown; evals never get it; method and seed are added
    old = tmp_path / "old.csv"
    episodes("td3", 0, [1.0], [0]).drop(columns=["switches", "method", "seed"]).to_csv(old, index=False)
    table = read_episodes(old, "phrl", 7)
    assert table["switches"].isna().all() and (table["method"] == "phrl").all() and (table["seed"] == 7).all()
    assert table["switches"].dtype == float  # a number column (sums and means over seeds), not one of None
    evals = tmp_path / "evals.csv"
    pd.DataFrame({c: [1] for c in EVAL_COLUMNS}).to_csv(evals, index=False)
    assert "switches" not in read_episodes(evals, "td3", 0, EVAL_COLUMNS).columns


def test_mean_ci_uses_the_sample_sd_of_three_seeds():
    mean, lo, hi = mean_ci(np.array([[1.0, 2.0, 6.0]]))
    half = 1.96 * np.std([1.0, 2.0, 6.0], ddof=1) / np.sqrt(3)
    np.testing.assert_allclose([mean[0], lo[0], hi[0]], [3.0, 3.0 - half, 3.0 + half])


def test_advice_exactly_at_the_still_advising_line_has_stopped():
    # ten episodes: advice in episode 9 (= 0.9 x 10) has stopped by the end; in episode 10 it has not
    assert last_advice_episode(np.arange(1, 11), np.eye(10, dtype=int)[8]) == 9.0
    assert np.isnan(last_advice_episode(np.arange(1, 11), np.eye(10, dtype=int)[9]))


def test_summary_keeps_the_methods_order_and_the_sample_sd_over_seeds():
    # 12 episodes a seed: the default window is the last 10
    returns = {0: [0.0] * 2 + [1.0] * 10, 1: [0.0] * 2 + [3.0] * 10, 2: [9.0] * 2 + [5.0] * 10}
    table = pd.concat([episodes("td3", s, returns[s], [0] * 12) for s in (0, 1, 2)]
                      + [episodes("phrl", 0, [1.0] * 12, [1] + [0] * 11)])
    s = summary(table)
    assert list(s["method"]) == ["td3", "phrl"]  # as the table lists them, not sorted
    td3 = s.set_index("method").loc["td3"]
    assert td3["final_return_mean"] == 3.0 and td3["final_return_std"] == 2.0  # sd of 1, 3, 5 (ddof 1)
    assert s.set_index("method").loc["phrl", "final_return_std"] == 0.0  # one seed: no spread to show
    # one seed still advised: its std is unknown, like its mean
    advised = pd.concat([episodes("phrl", 0, [1.0] * 10, [1] + [0] * 9),
                         episodes("phrl", 1, [1.0] * 10, [0, 1] + [0] * 8),
                         episodes("phrl", 2, [1.0] * 10, [0] * 9 + [1])])
    row = summary(advised).iloc[0]
    assert np.isnan(row["last_advice_episode_mean"]) and np.isnan(row["last_advice_episode_std"])
    assert summary(advised[advised["seed"] < 2]).iloc[0]["last_advice_episode_std"] == np.std([1, 2], ddof=1)


def test_logs_are_cut_by_task_in_the_order_the_dag_lists_them():
    from qdp.study.runs import split_by_task

    paths = ["p0", "p1", "w0", "w1", "w2", "w3"]
    assert split_by_task(paths, ["pendulum", "walker2d"], ["td3"], {"pendulum": [0, 1], "walker2d": [0, 1, 2, 3]}) \
        == [("pendulum", ["p0", "p1"]), ("walker2d", ["w0", "w1", "w2", "w3"])]
    assert split_by_task(paths, ["pendulum", "walker2d"], ["td3", "phrl"], {"pendulum": [0], "walker2d": [0, 1]}) \
        == [("pendulum", ["p0", "p1"]), ("walker2d", ["w0", "w1", "w2", "w3"])]
    with pytest.raises(LogError, match=r"expected 4 logs for tasks \['pendulum', 'walker2d'\], got 6"):
        split_by_task(paths, ["pendulum", "walker2d"], ["td3"], {"pendulum": [0], "walker2d": [0, 1, 2]})


def test_a_seed_matrix_is_episodes_by_seeds():
    from qdp.study.runs import seed_matrix

    table = pd.concat([episodes("td3", 0, [1.0, 2.0], [0, 0]), episodes("td3", 3, [5.0, 6.0, 7.0], [0, 0, 0])])
    matrix = seed_matrix(table, "return_raw")
    assert list(matrix.columns) == [0, 3] and list(matrix.index) == [1, 2, 3]
    assert matrix.loc[3, 3] == 7.0 and np.isnan(matrix.loc[3, 0])
    # an episode logged twice (a run resumed from a checkpoint before its last log line): the later line counts
    again = pd.concat([table, episodes("td3", 0, [1.0, 4.0], [0, 0]).iloc[[1]]])
    assert seed_matrix(again, "return_raw").loc[2, 0] == 4.0


def test_logs_are_read_method_major_and_seed_minor(tmp_path):
    from qdp.engine.runlog import EVAL_COLUMNS

    paths = []
    for method in ("td3", "phrl"):
        for seed in (0, 3):
            path = tmp_path / f"{method}{seed}.csv"
            episodes("x", 0, [float(seed)], [0]).drop(columns=["method", "seed"]).to_csv(path, index=False)
            paths.append(str(path))
    table = read_runs(paths, ["td3", "phrl"], [0, 3])
    assert list(zip(table["method"], table["seed"], table["return_raw"])) == [
        ("td3", 0, 0.0), ("td3", 3, 3.0), ("phrl", 0, 0.0), ("phrl", 3, 3.0)]
    assert list(table.index) == [0, 1, 2, 3]
    with pytest.raises(LogError, match=r"^expected 4 logs for methods \['td3', 'phrl'\] x seeds \[0, 3\], got 3$"):
        read_runs(paths[:3], ["td3", "phrl"], [0, 3])
    evals = tmp_path / "evals.csv"
    pd.DataFrame({c: [1.0] for c in EVAL_COLUMNS}).to_csv(evals, index=False)
    assert list(read_runs([str(evals)], ["td3"], [5], kind="evals")["seed"]) == [5]
    with pytest.raises(LogError, match="lacks columns"):  # an evals.csv is not an episodes log
        read_runs([str(evals)], ["td3"], [5])
    laid_out = []  # in runs' own folders, <method>/seed<k>/: listed out of order is an error, not a relabelling
    for method in ("td3", "phrl"):
        for seed in (0, 3):
            (tmp_path / method / f"seed{seed}").mkdir(parents=True)
            laid_out.append(str(Path(paths[len(laid_out)]).rename(tmp_path / method / f"seed{seed}" / "episodes.csv")))
    assert read_runs(laid_out, ["td3", "phrl"], [0, 3]).equals(table)
    with pytest.raises(LogError, match=r"phrl/seed0/episodes.csv: listed as td3 seed 0 \(logs go method-major"):
        read_runs(sorted(laid_out), ["td3", "phrl"], [0, 3])  # alphabetical: phrl first
    with pytest.raises(LogError, match=r"td3/seed3/episodes.csv: listed as td3 seed 0"):
        read_runs(laid_out[1::-1] + laid_out[2:], ["td3", "phrl"], [0, 3])
    (tmp_path / "seeds").mkdir()  # a folder of one's own whose name merely starts like a seed's
    mine = Path(laid_out[0]).rename(tmp_path / "seeds" / "a.csv")
    assert len(read_runs([str(mine)], ["td3"], [0])) == 1
