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
from qdp.study.layout import DPI, LIGHT, PANEL_LINES, FigurePlan, figure_plan  # noqa: E402
from qdp.study.runs import METHOD_LABELS, mean_ci, moving_average, seed_matrix, success_rates  # noqa: E402

HALF, WIDE = 5.4, 11.2
"""Figure widths (inches): half the report's page (two a row) and its whole width. A figure is drawn at the size
the page shows it (qdp.study.report shows each at its drawn width), so a point in a figure is a point on the page."""
LEGEND = 9
"""Legend font size (points, on the page)."""
LEGEND_ROW = 0.21
"""The height of a legend row at LEGEND points (inches)."""


def _save(fig, path: Path) -> None:
    path = Path(path)
    try:
        files.atomic_write(path, lambda tmp: fig.savefig(tmp, format=path.suffix[1:], dpi=DPI, bbox_inches="tight"))
    finally:
        plt.close(fig)


def _label(method: str) -> str:
    return METHOD_LABELS.get(method, method)


def _name(task: str) -> str:
    """A task's display name in a figure's title (Pendulum, not pendulum)."""
    return task_name(task)


def _width(methods) -> float:
    """A figure with one place per method (boxes, points) is half the page wide for up to PANEL_LINES methods, the
    whole width for more (15 slanted names in half a page overlapped)."""
    return HALF if len(list(methods)) <= PANEL_LINES else WIDE


def _panels_figure(panels: list[tuple[str, list[str]]], legend_entries: int, height: float = 2.7,
                   sharex: bool = True, sharey: bool = True):
    """A figure of one axes per panel (layout.figure_panels: title, methods), three a row, each with a cell for its
    legend under it (`legend_entries` at most, two columns), so a legend never covers a curve; one panel is half
    the page wide, more its whole width; the panels share, `sharey`, their y axis (a curve reads against every
    panel's) and, `sharex`, their x axis.
    Returns the figure and a list of (axes, legend cell, methods)."""
    cols = min(len(panels), 3)
    rows = math.ceil(len(panels) / cols)
    key = LEGEND_ROW * math.ceil(legend_entries / 2) + 0.05
    fig = plt.figure(figsize=(HALF if len(panels) == 1 else WIDE, rows * (height + key)), layout="constrained")
    grid = fig.add_gridspec(2 * rows, cols, height_ratios=[height, key] * rows)
    cells, first = [], None
    for i, (title, methods) in enumerate(panels):
        row, col = divmod(i, cols)
        ax = fig.add_subplot(grid[2 * row, col], sharex=first if sharex else None, sharey=first if sharey else None)
        first = first or ax
        cell = fig.add_subplot(grid[2 * row + 1, col])
        cell.set_axis_off()
        if title:
            ax.set_title(title, fontsize=10)
        cells.append((ax, cell, methods))
    return fig, cells


def _key(ax, cell) -> None:
    """The panel's legend, in the cell under it."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        cell.legend(handles, labels, loc="upper center", ncols=2, fontsize=LEGEND, frameon=False,
                    borderaxespad=0, handlelength=1.6, columnspacing=1.2)


def _plan(methods, plan: FigurePlan | None) -> FigurePlan:
    """The figure's plan: the study's (layout.figure_plan) with its panels cut to the `methods` drawn, else a plan
    of those methods alone."""
    present = list(dict.fromkeys(methods))
    if plan is None:
        return figure_plan(present)
    chosen = [(title, [m for m in members if m in present]) for title, members in plan.panels]
    return FigurePlan([(title, members) for title, members in chosen if members] or [("", present)], plan.lines)


def _method_ticks(ax, positions, methods: list[str]) -> None:
    """Method names under a categorical x axis at `positions`, slanted where there are more than 4, and ending at
    their tick where there are more than PANEL_LINES (centred, long names overlapped their neighbours')."""
    ax.set_xticks(list(positions), [_label(m) for m in methods])
    if len(methods) > PANEL_LINES:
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
                ax.axhline(level, color="black", ls=style, lw=0.8, label=label)
            else:
                where = "above" if level > high else "below"
                ax.plot([], [], color="black", ls=style, lw=0.8, label=f"{label}: {level:,.0f} ({where} the axis)")
    ax.set_ylim(low, high)


def _with_half_the_seeds(matrix: pd.DataFrame) -> pd.DataFrame:
    """The rows (episodes or steps) where at least half of the seeds have data: past them the mean would average
    fewer and fewer seeds (a jagged tail whose band vanishes)."""
    count = matrix.notna().sum(axis=1)
    return matrix[count >= (matrix.shape[1] + 1) // 2]


def _smoothed(part: pd.DataFrame, window: int) -> pd.DataFrame:
    """One method's episodes with each seed's `window`-episode moving average of the raw return ('smoothed')."""
    part = part.sort_values("episode").copy()
    part["smoothed"] = part.groupby("seed")["return_raw"].transform(lambda s: moving_average(s.to_numpy(), window))
    return part


def _band(ax, matrix: pd.DataFrame, method: str, plan: FigurePlan, label: str) -> None:
    """A method's mean over seeds (the matrix's columns) with its 95% band."""
    mean, lo, hi = mean_ci(matrix.to_numpy())
    line, = ax.plot(matrix.index, mean, label=label, **plan.line(method))
    ax.fill_between(matrix.index, lo, hi, color=line.get_color(), alpha=0.2)


def plot_reward(table: pd.DataFrame, task: str, path: Path, experts: dict | None = None, x: str = "episode",
                window: int = 10, plan: FigurePlan | None = None) -> None:
    """Moving-average raw training return vs episode (or env steps), mean and 95% band over seeds, drawn while at
    least half of the seeds have data; the y-axis fits the curves, the expert levels are lines or edge notes.
    `plan` (layout.figure_plan): the study's lines, and small multiples where it has more methods than a panel
    draws."""
    plan = _plan(table["method"], plan)
    seeds = table.groupby("method")["seed"].nunique()
    same = seeds.nunique() == 1  # one seed count: said once in the title, not in every legend entry
    fig, cells = _panels_figure(plan.panels, max(len(m) for _, m in plan.panels) + 2 * bool(experts))
    for ax, _, methods in cells:
        for method in methods:
            smoothed = _smoothed(table[table["method"] == method], window)
            if x == "episode":
                matrix = seed_matrix(smoothed, "smoothed")
            else:  # align seeds on a common step grid
                grid = pd.Index(sorted(smoothed["step"].unique()), name="step")
                matrix = pd.concat({s: g.set_index("step")["smoothed"].reindex(grid).ffill()
                                    for s, g in smoothed.groupby("seed")}, axis=1)
            matrix = _with_half_the_seeds(matrix)
            _band(ax, matrix, method, plan,
                  _label(method) if same else f"{_label(method)} ({matrix.shape[1]} seeds)")
    for ax, cell, _ in cells:
        _expert_lines(ax, experts)
        ax.set_xlabel("training episode" if x == "episode" else "env steps")
        _key(ax, cell)
    cells[0][0].set_ylabel(f"return ({window}-episode average)")
    over = f"{seeds.iloc[0]} seeds each" if same else "seeds"
    against = "" if x == "episode" else " against env steps"  # (the page shows both: titles that tell them apart)
    fig.suptitle(f"{_name(task)}: reward{against} (mean and 95% CI over {over})", fontsize=10)
    _save(fig, path)


def plot_success(table: pd.DataFrame, task: str, path: Path, plan: FigurePlan | None = None) -> None:
    """Box plot of per-seed success rates (fraction of training episodes above the threshold), each box, its median
    and its seeds in its method's colour (the plan's, as in every figure)."""
    rates = success_rates(table)
    methods = list(dict.fromkeys(table["method"]))
    plan = _plan(methods, plan)
    fig, ax = plt.subplots(figsize=(_width(methods), 3.4))
    data = [rates.loc[rates["method"] == m, "success_rate"].to_numpy() for m in methods]
    if not any((values > 0).any() for values in data):  # no box to draw: say so instead of an empty plot
        ax.text(0.5, 0.5, f"no successful episode in {len(table):,} training episodes\n"
                f"({len(methods)} methods, {rates['seed'].nunique()} seeds each)", ha="center", va="center",
                transform=ax.transAxes, fontsize=11)
        ax.set_axis_off()
        ax.set_title(f"{_name(task)}: success rate per seed", fontsize=10)
        _save(fig, path)
        return
    boxes = ax.boxplot(data, showfliers=False)  # every seed is drawn below, outliers too
    _method_ticks(ax, range(1, len(methods) + 1), methods)
    for i, (method, values) in enumerate(zip(methods, data), start=1):
        line = plan.line(method)
        for part in ("boxes", "medians", "whiskers", "caps"):  # whiskers and caps: two per box
            for artist in boxes[part][(i - 1) * len(boxes[part]) // len(data):i * len(boxes[part]) // len(data)]:
                artist.set(color=line["color"], linestyle=line["ls"], linewidth=2 if part == "medians" else 1.2)
        ax.scatter([i] * len(values), values, s=14, color=line["color"], edgecolors="k", linewidths=0.4, zorder=3)
    ax.set_ylabel("success rate over training episodes")
    ax.set_title(f"{_name(task)}: success rate per seed", fontsize=10)
    _save(fig, path)


def plot_suggestions(table: pd.DataFrame, task: str, path: Path, plan: FigurePlan | None = None) -> None:
    """Cumulative advice vs training episode, mean and 95% band over seeds (small multiples: plot_reward)."""
    plan = _plan(table["method"], plan)
    # each panel its own advice scale: 'always' spent ten times what any other did
    fig, cells = _panels_figure(plan.panels, max(len(m) for _, m in plan.panels), sharey=False)
    for ax, cell, methods in cells:
        for method in methods:
            matrix = seed_matrix(table[table["method"] == method], "advice_cumulative").ffill()
            _band(ax, matrix, method, plan, _label(method))
        ax.set_xlabel("training episode")
        _key(ax, cell)
    cells[0][0].set_ylabel("cumulative advice (steps advised)")
    fig.suptitle(f"{_name(task)}: suggestions (mean and 95% CI over seeds)", fontsize=10)
    _save(fig, path)


def plot_return_vs_advice(table: pd.DataFrame, task: str, path: Path, window: int = 10,
                          plan: FigurePlan | None = None) -> None:
    """What advice buys: at each training episode, the mean over seeds of the moving-average raw return against
    the mean advice spent so far, a line per method that gave advice (drawn while at least half of its seeds have
    data; small multiples: plot_reward); where no method gave advice, a sentence says so."""
    advising = [m for m, part in table.groupby("method", sort=False) if part["advice"].sum() > 0]
    if not advising:
        fig, ax = plt.subplots(figsize=(HALF, 2.0))
        ax.text(0.5, 0.5, "no method gave advice: no return against advice to draw", ha="center", va="center",
                transform=ax.transAxes, fontsize=11)
        ax.set_axis_off()
        ax.set_title(f"{_name(task)}: return against advice spent", fontsize=10)
        _save(fig, path)
        return
    plan = _plan(advising, plan)
    # unshared advice axes: 'always' spent ten times QDP's advice
    fig, cells = _panels_figure(plan.panels, max(len(m) for _, m in plan.panels), sharex=False)
    for ax, cell, methods in cells:
        for method in methods:
            part = _smoothed(table[table["method"] == method], window)
            returns = _with_half_the_seeds(seed_matrix(part, "smoothed"))
            advice = seed_matrix(part, "advice_cumulative").ffill().reindex(returns.index)
            ax.plot(advice.mean(axis=1), returns.mean(axis=1), label=_label(method), **plan.line(method))
        ax.set_xlabel("advice spent so far (steps, mean)")
        _key(ax, cell)
    cells[0][0].set_ylabel(f"return ({window}-episode average)")
    fig.suptitle(f"{_name(task)}: return against advice spent (means over seeds)", fontsize=10)
    _save(fig, path)


def _nothing_to_draw(path: Path, title: str) -> None:
    """Where no task has an expert-normalised score: a sentence saying why, not an empty plot."""
    fig, ax = plt.subplots(figsize=(HALF, 2.0))
    ax.text(0.5, 0.5, "no task's expert beats the random policy:\nno expert-normalised scores", ha="center",
            va="center", transform=ax.transAxes, fontsize=11)
    ax.set_axis_off()
    ax.set_title(title, fontsize=10)
    _save(fig, path)


PROFILE_TITLE = "performance profile (all tasks, all seeds)"
EFFICIENCY_TITLE = "sample efficiency (IQM over tasks and seeds, 95% CI)"


def plot_performance_profile(profile: dict, taus, path: Path, plan: FigurePlan | None = None) -> None:
    """Fraction of runs with expert-normalised score above tau, per method (rliable-style; small multiples:
    plot_reward)."""
    if not profile:
        return _nothing_to_draw(path, PROFILE_TITLE)
    plan = _plan(profile, plan)
    fig, cells = _panels_figure(plan.panels, max(len(m) for _, m in plan.panels))
    for ax, cell, methods in cells:
        for method in methods:
            ax.plot(taus, profile[method], label=_label(method), **plan.line(method))
        ax.set_xlabel("expert-normalised score tau")
        _key(ax, cell)
    cells[0][0].set_ylabel("fraction of runs with score > tau")
    fig.suptitle(PROFILE_TITLE, fontsize=10)
    _save(fig, path)


def plot_sample_efficiency(curves: pd.DataFrame, path: Path, plan: FigurePlan | None = None) -> None:
    """IQM of expert-normalised evaluation scores vs env steps with a bootstrap band (small multiples:
    plot_reward).

    `curves` columns: method, step, value, ci_low, ci_high.
    """
    if curves.empty:
        return _nothing_to_draw(path, EFFICIENCY_TITLE)
    plan = _plan(curves["method"], plan)
    fig, cells = _panels_figure(plan.panels, max(len(m) for _, m in plan.panels))
    for ax, cell, methods in cells:
        for method in methods:
            part = curves[curves["method"] == method]
            line, = ax.plot(part["step"], part["value"], marker="o", ms=3, label=_label(method),
                            **plan.line(method))
            ax.fill_between(part["step"], part["ci_low"], part["ci_high"], color=line.get_color(), alpha=0.2)
        ax.set_xlabel("fraction of each task's step budget")
        _key(ax, cell)
    cells[0][0].set_ylabel("IQM expert-normalised score")
    fig.suptitle(EFFICIENCY_TITLE, fontsize=10)
    _save(fig, path)


def plot_final_scores(per_seed: pd.DataFrame, task: str, path: Path, readings, plan: FigurePlan | None = None
                      ) -> None:
    """Per-seed final scores of each method under every reading (`readings`: (name, column) pairs, the primary
    one first, drawn filled and labelled "primary"): the figure the final-score claims are read from."""
    methods = list(dict.fromkeys(per_seed["method"]))
    plan = _plan(methods, plan)
    fig, ax = plt.subplots(figsize=(_width(methods), 3.9), layout="constrained")
    width = 0.8 / len(readings)
    markers = ("o", "x", "^")  # the reading is the marker; the colour stays the method's, as in every figure
    for j, (name, column) in enumerate(readings):
        for i, method in enumerate(methods):
            values = per_seed.loc[per_seed["method"] == method, column].to_numpy(float)
            xs = [i + (j - (len(readings) - 1) / 2) * width] * len(values)
            colour = plan.line(method)["color"]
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
    ax.set_ylabel("normalised score (0 random, 1 expert)")
    ax.set_title(f"{_name(task)}: final score per seed, each reading (bar: mean)", fontsize=10)
    # under the axes, off the points (on them it covered some)
    fig.legend(loc="outside lower center", ncols=len(readings) if len(methods) > PANEL_LINES else 1,
               fontsize=LEGEND, frameon=False)
    _save(fig, path)


LABEL_SLOTS = ((0, -10), (0, 6), (0, -20), (0, 16), (0, -30), (0, 26), ("right", -2), ("left", -2), (0, -40),
               (0, 36), ("right", 8), ("left", 8), ("right", -12), ("left", -12), (0, -50), (0, 46),
               ("right", 18), ("left", 18), ("right", -22), ("left", -22), (0, -60), (0, 56))
"""Where a point's name goes (its baseline's centre, in points from the point; rows 10 points apart, an 8-point
name's height with its descent): under, over, a step and two further each way, beside it on the right and on the
left, then (where many names crowd) a third step each way and a step above and below each side, then a fourth each
way and two beside, then a fifth."""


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


def _ink(colour: str):
    """A method's colour as text on white: a light shade (layout.LIGHT: a budget-matched variant's) darkened to
    55%, so its name stays legible in its method's hue."""
    if colour not in LIGHT:
        return colour
    return tuple(0.55 * v for v in matplotlib.colors.to_rgb(colour))


def _name_points(ax, named: list[tuple[str, float, float, str]], curves=(), size: float = 8,
                 marker: float = 3) -> None:
    """Name each (method, x, y, colour) point in small outlined text (`size` points), in the first of LABEL_SLOTS
    whose box (the name as drawn, its descent included, in points) overlaps the fewest names already placed, then
    covers the fewest segments of `curves` (each a sequence of (x, y) in data units) and of their points but the one
    named (these grown by `marker` points). A name placed past the second row, or beside its point off its baseline,
    gets a thin line back to the point."""
    from matplotlib.font_manager import FontProperties

    ax.autoscale_view()
    scale = ax.figure.dpi / 72
    renderer, font = ax.figure.canvas.get_renderer(), FontProperties(size=size)
    segments, markers = [], []
    for curve in curves:
        points = [tuple(ax.transData.transform(point) / scale) for point in curve]
        segments += list(zip(points, points[1:]))
        markers += points
    placed = []
    for method, x, y, colour in named:
        name = METHOD_LABELS.get(method, method)
        px, py = ax.transData.transform((x, y)) / scale
        width, height, descent = (v / scale for v in renderer.get_text_width_height_descent(name, font, ismath=False))
        half = width / 2 + 1  # (+ the white outline)
        sides = {"right": half + 5, "left": -half - 5}
        offsets = [(sides.get(dx, dx), dy) for dx, dy in LABEL_SLOTS]
        boxes = {(ox, oy): (px + ox - half, py + oy - descent, px + ox + half, py + oy + height - descent)
                 for ox, oy in offsets}
        others = [point for point in markers if point != (px, py)]
        offset = min(boxes, key=lambda o: _covered(boxes[o], placed, segments, others, marker))  # first of equals
        placed.append(boxes[offset])
        far = abs(offset[1]) > 22 or (abs(offset[0]) > 0 and abs(offset[1]) > 6)  # a thin line back to its point
        ax.annotate(name, (x, y), xytext=offset, textcoords="offset points", ha="center", fontsize=size,
                    color=_ink(colour), zorder=4,
                    path_effects=[patheffects.withStroke(linewidth=2, foreground="white")],
                    arrowprops=dict(arrowstyle="-", color=_ink(colour), lw=0.6, shrinkA=1, shrinkB=marker + 1,
                                    alpha=0.7) if far else None)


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


def _lead(members: list[str], plan: FigurePlan) -> str:
    """A family's lead method, whose colour its curve takes: its first with a solid line (a budget-matched variant's
    light shade is its target's), else its first."""
    return next((m for m in members if plan.line(m)["ls"] == "-"), members[0])


def _frontier_panel(ax, per_seed: pd.DataFrame, column: str, gates: dict[str, str], plan: FigurePlan,
                    legend: bool) -> None:
    """One reading of the frontier on `ax`: a small point per seed, the methods' means joined per family, a curve's
    points named. A method's seeds, mean and name are in its own colour, as in every figure; a family's curve in
    its lead method's."""
    means = per_seed.groupby("method", sort=False)[["advice_total", column]].mean()
    families = list(dict.fromkeys(gates.get(m, m) for m in means.index))
    named, curves = [], []
    for family in families:
        members = [m for m in means.index if gates.get(m, m) == family]
        colour = plan.line(_lead(members, plan))["color"]
        for method in members:
            part = per_seed[per_seed["method"] == method]
            ax.scatter(part["advice_total"], part[column], s=10, color=plan.line(method)["color"], alpha=0.35,
                       linewidths=0)
        curve = means.loc[members].sort_values("advice_total")
        names = ", ".join(METHOD_LABELS.get(m, m) for m in curve.index)
        label = family if names == family else f"{family} ({names})"  # 'risk', not 'risk (risk)'
        ax.plot(curve["advice_total"], curve[column], marker="o", ms=6, color=colour, zorder=3,
                label=textwrap.fill(label, 38, subsequent_indent="  ") if legend else None)
        others = [m for m in curve.index if plan.line(m)["color"] != colour]
        if others:  # a member's mean in its own colour over the curve's marker
            ax.scatter(curve.loc[others, "advice_total"], curve.loc[others, column], s=36, zorder=4,
                       color=[plan.line(m)["color"] for m in others], edgecolors=colour, linewidths=1.0)
        curves.append(curve[["advice_total", column]].to_numpy())
        if len(curve) > 1:  # which budget is which point: a curve's members are named beside their means
            named += [(method, x, y, plan.line(method)["color"])
                      for method, (x, y) in curve[["advice_total", column]].iterrows()]
    _name_points(ax, named, curves)


def plot_frontier(per_seed: pd.DataFrame, task: str, path: Path, gates: dict[str, str],
                  plan: FigurePlan | None = None) -> None:
    """The advice-efficiency frontier: final score against advice spent, one small point per seed and a large one
    per method (its means), the methods of one family (`gates`: method -> `layout.query_family`) joined in order of
    advice spent, so each rule is a curve across its budgets; each point of a curve is named beside it, off the
    other names, means and curves, and the legend (wrapped) sits beside the axes, off the points. One panel per
    reading of FRONTIER_PANELS (the evaluations' only where some seed was evaluated), on one advice axis: the
    training reading on top, the agent alone under it. `plan` (layout.figure_plan): the study's colours."""
    plan = _plan(per_seed["method"], plan)
    primary, *others = FRONTIER_PANELS
    panels = [primary] + [(c, label) for c, label in others if c in per_seed and per_seed[c].notna().any()]
    fig, axes = plt.subplots(len(panels), 1, sharex=True, squeeze=False, figsize=(7.6, 4.2 + 3.0 * (len(panels) - 1)))
    linear_below = _advice_axis(axes[-1, 0], per_seed["advice_total"])
    for i, (ax, (column, label)) in enumerate(zip(axes[:, 0], panels)):
        _frontier_panel(ax, per_seed, column, gates, plan, legend=i == 0)
        ax.set_ylabel(label, fontsize=9)
    axes[-1, 0].set_xlabel("advice spent per seed (advised steps" + (f"; log scale above {linear_below:,.0f})"
                                                                     if linear_below else ")"))
    axes[0, 0].set_title(f"{_name(task)}: score against advice, by query rule", fontsize=10)
    axes[0, 0].legend(fontsize=LEGEND, loc="upper left", bbox_to_anchor=(1.02, 1), borderaxespad=0)
    _save(fig, path)
