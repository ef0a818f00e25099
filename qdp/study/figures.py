"""The paper's per-task figures (Fig. 4-18): reward curves, success-rate boxes, cumulative advice."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib import patheffects, ticker  # noqa: E402

from qdp import files
from qdp.study.answer import task_name  # noqa: E402
from qdp.study.claims import EVALS_WORDS, TAIL_WORDS  # noqa: E402
from qdp.study.runs import METHOD_LABELS, mean_ci, moving_average, seed_matrix, success_rates  # noqa: E402

DPI = 160
"""Figures are written at this resolution (6 x 4 inches: 960 x 640 pixels)."""
LEGEND = 9
"""Legend font size (points)."""
CROWDED = 8
"""A legend of more entries goes beside the axes, not on them (the zoo's 15 methods covered the curves)."""


def _save(fig, path: Path) -> None:
    path = Path(path)
    try:
        files.atomic_write(path, lambda tmp: fig.savefig(tmp, format=path.suffix[1:], dpi=DPI, bbox_inches="tight"))
    finally:
        plt.close(fig)


PAPER_ORDER = ("td3", "qdp-hrl", "phrl", "qdp-subhrl", "phrl-matched")
"""The paper's methods keep one colour each in every figure of every study (C0, C1, ...)."""


def _line(method: str, methods) -> dict:
    """A method's line, the same in every figure of a study: the paper's methods their own colours (PAPER_ORDER),
    any other one the next colours in name order among the study's others (`methods`: every method the figure
    draws); past ten colours the same ten dashed (a study of more than ten methods had two with one colour)."""
    others = sorted(m for m in dict.fromkeys(methods) if m not in PAPER_ORDER)
    i = PAPER_ORDER.index(method) if method in PAPER_ORDER else len(PAPER_ORDER) + others.index(method)
    return {"color": f"C{i % 10}", "ls": "-" if i < 10 else "--"}


def _name(task: str) -> str:
    """A task's display name in a figure's title (Pendulum, not pendulum)."""
    return task_name(task)


def _legend(ax, beside: bool = False) -> None:
    """The axes' legend: on the axes where it is short, beside them (right, top-aligned) where it has more than
    CROWDED entries or where `beside` (curves that fill every corner)."""
    if beside or len(ax.get_legend_handles_labels()[1]) > CROWDED:
        ax.legend(fontsize=LEGEND - 1, loc="upper left", bbox_to_anchor=(1.02, 1), borderaxespad=0)
    else:
        ax.legend(fontsize=LEGEND)


def _method_ticks(ax, positions, methods: list[str]) -> None:
    """Method names under a categorical x axis at `positions`, slanted where there are more than 4, and ending at
    their tick where there are more than CROWDED (centred, long names overlapped their neighbours')."""
    ax.set_xticks(list(positions), [METHOD_LABELS.get(m, m) for m in methods])
    if len(methods) > CROWDED:
        plt.setp(ax.get_xticklabels(), rotation=45, ha="right", rotation_mode="anchor")
    elif len(methods) > 4:
        ax.tick_params(axis="x", labelrotation=25)


def _expert_lines(ax, experts: dict | None) -> None:
    """The expert and sub-optimal expert levels as horizontal lines where they fall inside the axis, else as a
    legend entry saying where they are ("expert: 4,048 (above the axis)"): an expert far above every curve would
    squeeze the curves into the bottom of the plot, and a note on the axes could sit under the legend."""
    if not experts:
        return
    low, high = ax.get_ylim()
    for name, style in (("expert", "-"), ("subexpert", "--")):
        if name in experts:
            label = "expert" if name == "expert" else "sub-optimal expert"
            level = float(experts[name]["eval_mean"])
            if low <= level <= high:
                ax.axhline(level, color="grey", ls=style, lw=1, label=label)
            else:
                where = "above" if level > high else "below"
                ax.plot([], [], color="grey", ls=style, lw=1, label=f"{label}: {level:,.0f} ({where} the axis)")
    ax.set_ylim(low, high)


def _with_half_the_seeds(matrix: pd.DataFrame) -> pd.DataFrame:
    """The rows (episodes or steps) where at least half of the seeds have data: past them the mean would average
    fewer and fewer seeds (a jagged tail whose band vanishes)."""
    count = matrix.notna().sum(axis=1)
    return matrix[count >= (matrix.shape[1] + 1) // 2]


def plot_reward(table: pd.DataFrame, task: str, path: Path, experts: dict | None = None, x: str = "episode",
                window: int = 10) -> None:
    """Moving-average raw training return vs episode (or env steps), mean and 95% band over seeds, drawn while at
    least half of the seeds have data; the y-axis fits the curves, the expert levels are lines or edge notes."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for method, part in table.groupby("method", sort=False):
        smoothed = part.sort_values("episode").copy()
        smoothed["smoothed"] = smoothed.groupby("seed")["return_raw"].transform(
            lambda s: moving_average(s.to_numpy(), window))
        if x == "episode":
            matrix = seed_matrix(smoothed, "smoothed")
        else:  # align seeds on a common step grid
            grid = pd.Index(sorted(smoothed["step"].unique()), name="step")
            matrix = pd.concat({s: g.set_index("step")["smoothed"].reindex(grid).ffill()
                                for s, g in smoothed.groupby("seed")}, axis=1)
        matrix = _with_half_the_seeds(matrix)
        mean, lo, hi = mean_ci(matrix.to_numpy())
        line, = ax.plot(matrix.index, mean, label=f"{METHOD_LABELS.get(method, method)} ({matrix.shape[1]} seeds)",
                        **_line(method, table["method"]))
        ax.fill_between(matrix.index, lo, hi, color=line.get_color(), alpha=0.2)
    _expert_lines(ax, experts)
    ax.set_xlabel("training episode" if x == "episode" else "env steps")
    ax.set_ylabel(f"return ({window}-episode moving average)")
    ax.set_title(f"{_name(task)}: reward (mean, 95% CI over seeds; drawn while at least half have data)", fontsize=10)
    _legend(ax)
    _save(fig, path)


def plot_success(table: pd.DataFrame, task: str, path: Path) -> None:
    """Box plot of per-seed success rates (fraction of training episodes above the threshold)."""
    rates = success_rates(table)
    methods = list(dict.fromkeys(table["method"]))
    fig, ax = plt.subplots(figsize=(6, 4))
    data = [rates.loc[rates["method"] == m, "success_rate"].to_numpy() for m in methods]
    if not any((values > 0).any() for values in data):  # no box to draw: say so instead of an empty plot
        ax.text(0.5, 0.5, f"no successful episode in {len(table):,} training episodes\n"
                f"({len(methods)} methods, {rates['seed'].nunique()} seeds each)", ha="center", va="center",
                transform=ax.transAxes, fontsize=11)
        ax.set_axis_off()
        ax.set_title(f"{_name(task)}: success rate per seed")
        _save(fig, path)
        return
    ax.boxplot(data)
    _method_ticks(ax, range(1, len(methods) + 1), methods)
    for i, values in enumerate(data, start=1):
        ax.scatter([i] * len(values), values, s=12, color="k", zorder=3)
    ax.set_ylabel("success rate over training episodes")
    ax.set_title(f"{_name(task)}: success rate per seed")
    _save(fig, path)


def plot_suggestions(table: pd.DataFrame, task: str, path: Path) -> None:
    """Cumulative advice vs training episode, mean and 95% band over seeds."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for method, part in table.groupby("method", sort=False):
        matrix = seed_matrix(part, "advice_cumulative").ffill()
        mean, lo, hi = mean_ci(matrix.to_numpy())
        line, = ax.plot(matrix.index, mean, label=METHOD_LABELS.get(method, method), **_line(method, table["method"]))
        ax.fill_between(matrix.index, lo, hi, color=line.get_color(), alpha=0.2)
    ax.set_xlabel("training episode")
    ax.set_ylabel("cumulative advice (steps advised)")
    ax.set_title(f"{_name(task)}: suggestions")
    _legend(ax, beside=True)  # cumulative curves leave no corner empty on every task (Pendulum's PHRL was covered)
    _save(fig, path)


def plot_return_vs_advice(table: pd.DataFrame, task: str, path: Path, window: int = 10) -> None:
    """Moving-average raw return against cumulative advice, one line per seed: what each piece of advice buys."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for method, part in table.groupby("method", sort=False):
        if part["advice"].sum() == 0:
            continue
        for j, (_, run) in enumerate(part.groupby("seed")):
            run = run.sort_values("episode")
            ax.plot(run["advice_cumulative"], moving_average(run["return_raw"].to_numpy(), window),
                    **_line(method, table["method"]),
                    alpha=0.7, lw=1, label=METHOD_LABELS.get(method, method) if j == 0 else None)
    ax.set_xlabel("cumulative advice (steps advised)")
    ax.set_ylabel(f"return ({window}-episode moving average)")
    ax.set_title(f"{_name(task)}: return vs advice given")
    if ax.get_legend_handles_labels()[0]:
        _legend(ax)
    _save(fig, path)


def _legend_or_nothing(ax, drawn: bool) -> None:
    """A legend, or where nothing could be drawn, why (no task has an expert-normalised score)."""
    if drawn:
        _legend(ax)
    else:
        ax.text(0.5, 0.5, "no task's expert beats the random policy:\nno expert-normalised scores",
                ha="center", va="center", transform=ax.transAxes)


def plot_performance_profile(profile: dict, taus, path: Path) -> None:
    """Fraction of runs with expert-normalised score above tau, per method (rliable-style)."""
    fig, ax = plt.subplots(figsize=(5, 4))
    for method, fractions in profile.items():
        ax.plot(taus, fractions, label=METHOD_LABELS.get(method, method), **_line(method, profile))
    ax.set_xlabel("expert-normalised score tau")
    ax.set_ylabel("fraction of runs with score > tau")
    ax.set_title("performance profile (all tasks, all seeds)")
    _legend_or_nothing(ax, bool(profile))
    _save(fig, path)


def plot_sample_efficiency(curves: pd.DataFrame, path: Path) -> None:
    """IQM of expert-normalised evaluation scores vs env steps with a bootstrap band.

    `curves` columns: method, step, value, ci_low, ci_high.
    """
    fig, ax = plt.subplots(figsize=(6, 4))
    for method, part in curves.groupby("method", sort=False):
        line, = ax.plot(part["step"], part["value"], marker="o", ms=3, label=METHOD_LABELS.get(method, method),
                        **_line(method, curves["method"]))
        ax.fill_between(part["step"], part["ci_low"], part["ci_high"], color=line.get_color(), alpha=0.2)
    ax.set_xlabel("fraction of each task's step budget")
    ax.set_ylabel("IQM expert-normalised score")
    ax.set_title("sample efficiency (IQM over tasks and seeds, 95% CI)")
    _legend_or_nothing(ax, not curves.empty)
    _save(fig, path)


def plot_final_scores(per_seed: pd.DataFrame, task: str, path: Path, readings) -> None:
    """Per-seed final scores of each method under every reading (`readings`: (name, column) pairs, the primary
    one first, drawn filled and labelled "primary"): the figure the final-score claims are read from."""
    methods = list(dict.fromkeys(per_seed["method"]))
    fig, ax = plt.subplots(figsize=(6, 4))
    width = 0.8 / len(readings)
    markers = ("o", "x", "^")  # the reading is the marker; the colour stays the method's, as in every figure
    for j, (name, column) in enumerate(readings):
        for i, method in enumerate(methods):
            values = per_seed.loc[per_seed["method"] == method, column].to_numpy(float)
            xs = [i + (j - (len(readings) - 1) / 2) * width] * len(values)
            colour = _line(method, methods)["color"]
            ax.scatter(xs, values, s=22, color=colour, marker=markers[j % len(markers)], zorder=3)
            if len(values):
                ax.hlines(values.mean(), xs[0] - width / 2.5, xs[0] + width / 2.5, color=colour, lw=2)
        ax.scatter([], [], s=22, color="0.35", marker=markers[j % len(markers)],
                   label=f"{name} (primary)" if j == 0 else name)
    _method_ticks(ax, range(len(methods)), methods)
    low, high = ax.get_ylim()
    for level, style in ((0.0, ":"), (1.0, "-")):  # the random policy and the expert, where the data reach them
        if low <= level <= high:
            ax.axhline(level, color="grey", lw=0.8, ls=style)
    ax.set_ylim(low, high)
    ax.set_ylabel("expert-normalised score (0 random, 1 expert)")
    ax.set_title(f"{_name(task)}: final score per seed, each reading (bar: mean)", fontsize=10)
    ax.legend(fontsize=LEGEND)
    _save(fig, path)


LABEL_SLOTS = ((0, -9), (0, 6), (0, -17), (0, 14), (0, -25), (0, 22), ("right", -2), ("left", -2), (0, -33),
               (0, 30), ("right", 6), ("left", 6), ("right", -10), ("left", -10))
"""Where a point's name goes (its baseline's centre, in points from the point): under, over, a step and two further
each way, beside it on the right and on the left, then (where many names crowd) a third step each way and a step
above and below each side."""


def _crosses(box: tuple[float, float, float, float], start, end) -> bool:
    """Does the segment from `start` to `end` (x, y) meet the box (left, bottom, right, top)? (Liang-Barsky: the
    part of the segment's parameter range [0, 1] inside each of the box's four half-planes must overlap.)"""
    (x0, y0), (x1, y1) = start, end
    low, high = 0.0, 1.0
    for p, q in ((x0 - x1, x0 - box[0]), (x1 - x0, box[2] - x0), (y0 - y1, y0 - box[1]), (y1 - y0, box[3] - y0)):
        if p == 0:
            if q < 0:  # parallel to this side and outside it
                return False
        elif p < 0:
            low = max(low, q / p)
        else:
            high = min(high, q / p)
    return low <= high


def _name_points(ax, named: list[tuple[str, float, float, str]], curves=(), size: float = 6.5,
                 marker: float = 3) -> None:
    """Name each (method, x, y, colour) point in small outlined text (`size` points), in the first of LABEL_SLOTS
    whose box (0.56 `size` points a character wide and 1.1 `size` high, at 72 per inch) overlaps the fewest names
    already placed, then covers the fewest segments of `curves` (each a sequence of (x, y) in data units) and of
    their points but the one named (these grown by `marker` points)."""
    ax.autoscale_view()
    scale, char, height = ax.figure.dpi / 72, 0.56 * size, 1.1 * size
    segments, markers = [], []
    for curve in curves:
        points = [tuple(ax.transData.transform(point) / scale) for point in curve]
        segments += list(zip(points, points[1:]))
        markers += points
    placed = []
    for method, x, y, colour in named:
        name = METHOD_LABELS.get(method, method)
        px, py = ax.transData.transform((x, y)) / scale
        half = char * len(name) / 2 + 1
        sides = {"right": half + 5, "left": -half - 5}
        offsets = [(sides.get(dx, dx), dy) for dx, dy in LABEL_SLOTS]
        boxes = {(ox, oy): (px + ox - half, py + oy - 1, px + ox + half, py + oy + height) for ox, oy in offsets}
        others = [point for point in markers if point != (px, py)]
        offset = min(boxes, key=lambda o: _covered(boxes[o], placed, segments, others, marker))  # first of equals
        placed.append(boxes[offset])
        ax.annotate(name, (x, y), xytext=offset, textcoords="offset points", ha="center", fontsize=size,
                    color=colour, zorder=4, path_effects=[patheffects.withStroke(linewidth=2, foreground="white")])


def _covered(box, placed, segments, markers, marker: float) -> tuple[int, int]:
    """What a name's box would hide: (how many of the `placed` boxes it overlaps, how many of the `segments` it
    meets plus how many of the `markers` lie within `marker` of it)."""
    names = sum(box[0] < q[2] and q[0] < box[2] and box[1] < q[3] and q[1] < box[3] for q in placed)
    grown = (box[0] - marker, box[1] - marker, box[2] + marker, box[3] + marker)
    return names, sum(_crosses(box, *segment) for segment in segments) + sum(_crosses(grown, p, p) for p in markers)


def _advice_axis(ax, advice: pd.Series) -> float | None:
    """Where the advice spent spans more than a decade (budgets are set by factors: p = 0.02, 0.07, 0.2; caps at a
    third and two thirds; `always` 10 times QDP's), a symmetric-log x axis, linear from 0 (no advice) to the power of
    10 at or below the smallest positive value and logarithmic above it, with plain numbers; returns that power, or
    None where the axis stays linear."""
    positive = advice[advice > 0]
    if positive.empty or positive.max() <= 10 * positive.min():
        return None
    low = math.floor(math.log10(positive.min()))
    ax.set_xscale("symlog", linthresh=10.0 ** low, linscale=0.5)
    # ticks at 0 and the powers of 10 from there on, minor ones at 2-9 times them (none inside the linear part,
    # where they would crowd 0)
    decades = range(low, 1 + math.floor(math.log10(positive.max())))
    ax.xaxis.set_major_locator(ticker.FixedLocator([0.0] + [10.0 ** k for k in decades]))
    ax.xaxis.set_minor_locator(ticker.FixedLocator([m * 10.0 ** k for k in decades for m in range(2, 10)]))
    ax.xaxis.set_major_formatter(ticker.FuncFormatter(lambda value, _: f"{value:,.0f}"))
    return 10.0 ** low


FRONTIER_PANELS = (("final_score_train", f"final score ({TAIL_WORDS} of training,\nexpert-normalised)"),
                   ("final_score_last3", f"the agent alone: final score\n(mean of the {EVALS_WORDS} evaluations)"))
"""The frontier's readings, a panel each (the first the claims' primary one; per-seed columns): the training
episodes' return includes the steps the expert flew while the return gate was open, the deterministic evaluations
(no advice, no exploration noise) are the agent's alone."""


def _frontier_panel(ax, per_seed: pd.DataFrame, column: str, gates: dict[str, str], legend: bool) -> None:
    """One reading of the frontier on `ax`: a small point per seed, the methods' means joined per family, a curve's
    points named."""
    means = per_seed.groupby("method", sort=False)[["advice_total", column]].mean()
    families = list(dict.fromkeys(gates.get(m, m) for m in means.index))
    named, curves = [], []
    for j, family in enumerate(families):
        members = [m for m in means.index if gates.get(m, m) == family]
        colour = f"C{j}"
        for method in members:
            part = per_seed[per_seed["method"] == method]
            ax.scatter(part["advice_total"], part[column], s=10, color=colour, alpha=0.35, linewidths=0)
        curve = means.loc[members].sort_values("advice_total")
        names = ", ".join(METHOD_LABELS.get(m, m) for m in curve.index)
        label = family if names == family else f"{family} ({names})"  # 'risk', not 'risk (risk)'
        ax.plot(curve["advice_total"], curve[column], marker="o", ms=6, color=colour, zorder=3,
                label=textwrap.fill(label, 38, subsequent_indent="  ") if legend else None)
        curves.append(curve[["advice_total", column]].to_numpy())
        if len(curve) > 1:  # which budget is which point: a curve's members are named beside their means
            named += [(method, x, y, colour) for method, (x, y) in curve[["advice_total", column]].iterrows()]
    _name_points(ax, named, curves)


def plot_frontier(per_seed: pd.DataFrame, task: str, path: Path, gates: dict[str, str]) -> None:
    """The advice-efficiency frontier: final score against advice spent, one small point per seed and a large one
    per method (its means), the methods of one family (`gates`: method -> `layout.query_family`) joined in order of
    advice spent, so each rule is a curve across its budgets; each point of a curve is named beside it, off the
    other names, means and curves, and the legend (wrapped) sits beside the axes, off the points. One panel per
    reading of FRONTIER_PANELS (the evaluations' only where some seed was evaluated), on one advice axis: the
    training reading on top, the agent alone under it."""
    primary, *others = FRONTIER_PANELS
    panels = [primary] + [(c, label) for c, label in others if c in per_seed and per_seed[c].notna().any()]
    fig, axes = plt.subplots(len(panels), 1, sharex=True, squeeze=False, figsize=(7.5, 4.5 + 3.2 * (len(panels) - 1)))
    linear_below = _advice_axis(axes[-1, 0], per_seed["advice_total"])
    for i, (ax, (column, label)) in enumerate(zip(axes[:, 0], panels)):
        _frontier_panel(ax, per_seed, column, gates, legend=i == 0)
        ax.set_ylabel(label, fontsize=9)
    axes[-1, 0].set_xlabel("advice spent per seed (advised steps" + (f"; log scale above {linear_below:,.0f})"
                                                                     if linear_below else ")"))
    axes[0, 0].set_title(f"{_name(task)}: score against advice, by query rule", fontsize=10)
    axes[0, 0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1), borderaxespad=0)
    _save(fig, path)
