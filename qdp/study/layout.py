"""The study's names that the Snakemake rules, `qdp status` and the report all use, each spelt here once: the
figure kinds, the tables and the per-seed-group rule names. The run files' names are qdp.runfiles'.
"""

from __future__ import annotations

from dataclasses import dataclass, field

FIGURE_KINDS = ("reward", "final_score", "success", "suggestions", "reward_steps", "return_vs_advice", "frontier")
"""The per-task figures (`<task>_<kind>.png`), in the order the report shows them."""

DPI = 160
"""Figures are written at this resolution (the report reads a figure's drawn size from its pixels and this)."""

CROSS_TASK_FIGURES = ("performance_profile", "sample_efficiency")
"""The figures over all tasks, shown after the per-task sections."""

STUDY_TABLES = ("summary", "per_seed", "aggregates", "probability_of_improvement", "human_cost", "claims",
                "sample_efficiency")
"""The tables under reports/<study>/tables/ (`<table>.csv`)."""


def seed_tag(seeds) -> str:
    """A seed group's tag in rule, log and work-folder names: (0, 1, 2) -> "0_1_2"."""
    return "_".join(map(str, seeds))


def train_rule(seeds) -> str:
    """The Snakemake rule that trains one seed group of any (task, method): `train_method_s0_1_2`."""
    return f"train_method_s{seed_tag(seeds)}"


ADVISOR_WORDS = {"subexpert": "sub-optimal expert", "human": "a person"}
RULE_WORDS = {"bernoulli": "random", "never": "no advice"}
"""advice.query_rule names as the frontier's legend and docs/zoo.md say them (the others are their own word)."""


def query_family(rule: str, advisor: str) -> str:
    """The frontier curve a method is drawn on, in words: its query rule (RULE_WORDS), and its advisor where that is
    not the expert (the sub-optimal expert's QDP-HRL is not another budget of the expert's: joined, the line would
    show the expert's effect as a budget's)."""
    word = RULE_WORDS.get(rule, rule)
    return word if advisor == "expert" else f"{word}, {ADVISOR_WORDS.get(advisor, advisor)}"


PANEL_LINES = 8
"""A figure panel draws at most this many methods' lines; a study of more is drawn as small multiples."""
REFERENCES = ("td3", "qdp-hrl")
"""The methods drawn in every panel of a study of many (those it has): every panel reads against the paper's
baseline and its method."""


def figure_panels(methods, families: dict[str, str], matched: dict[str, str]) -> list[tuple[str, list[str]]]:
    """The panels (title, methods) a study's per-method figures draw: one panel of every method where there are at
    most PANEL_LINES, else small multiples, each the REFERENCES plus whole query-rule families (`families`: method
    -> query_family; a budget-matched variant, `matched`: method -> the method it matches, sits with that method's
    family) placed first-fit in the study's order, a family too large for one panel cut in order. The title names
    the families ('' for a single panel)."""
    methods = list(dict.fromkeys(methods))
    if len(methods) <= PANEL_LINES:
        return [("", methods)]
    references = [m for m in REFERENCES if m in methods]
    groups: dict[str, list[str]] = {}
    for method in methods:
        if method not in references:
            groups.setdefault(families.get(matched.get(method, method), method), []).append(method)
    room = PANEL_LINES - len(references)
    panels: list[tuple[list[str], list[str]]] = []  # (family names, methods other than the references)
    for family, members in groups.items():
        for start in range(0, len(members), room):
            part = members[start:start + room]
            spot = next((p for p in panels if len(p[1]) + len(part) <= room), None)
            if spot is None:
                spot = ([], [])
                panels.append(spot)
            if family not in spot[0]:
                spot[0].append(family)
            spot[1].extend(part)
    return [(", ".join(names), references + [m for m in methods if m in chosen]) for names, chosen in panels]


PAPER_ORDER = ("td3", "qdp-hrl", "phrl", "qdp-subhrl", "phrl-matched")
"""The paper's methods keep one colour each (COLOURS, in this order) in every figure of every study."""
COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
           "#17becf")
"""matplotlib's ten default colours (tab10); LIGHT: the light shade of each (tab20's odd ones)."""
LIGHT = ("#aec7e8", "#ffbb78", "#98df8a", "#ff9896", "#c5b0d5", "#c49c94", "#f7b6d2", "#c7c7c7", "#dbdb8d",
         "#9edae5")


def method_lines(methods, matched: dict[str, str] | None = None) -> dict[str, tuple[str, str]]:
    """Each method's line (colour, line style), the same in every figure of a study: the paper's methods their
    PAPER_ORDER colours, solid; a budget-matched variant (`matched`: method -> the method it matches) the light
    shade of its target's colour, dashed (random@novelty reads as novelty's budget); the other methods, in the
    study's order, the colours no method of the study has taken, solid, then the light shades still free, dashed
    (past twenty the shades again)."""
    methods, matched = list(dict.fromkeys(methods)), dict(matched or {})
    lines = {m: (COLOURS[PAPER_ORDER.index(m)], "-") for m in methods if m in PAPER_ORDER}
    free = [c for c in COLOURS if c not in {colour for colour, _ in lines.values()}]
    others = [m for m in methods if m not in lines and m not in matched]
    for method in others[:len(free)]:
        lines[method] = (free.pop(0), "-")
    for method in methods:
        target = lines.get(matched.get(method, ""), ("", ""))[0]
        if method not in lines and target in COLOURS:  # a target drawn in a shade itself has none to lend
            lines[method] = (LIGHT[COLOURS.index(target)], "--")
    shades = [c for c in LIGHT if c not in {colour for colour, _ in lines.values()}] or list(LIGHT)
    for i, method in enumerate(m for m in methods if m not in lines):
        lines[method] = (shades[i % len(shades)], "--")
    return lines


@dataclass(frozen=True)
class FigurePlan:
    """How a study's figures draw its methods: the panels (figure_panels) and each method's line (method_lines)."""

    panels: list[tuple[str, list[str]]]
    lines: dict[str, tuple[str, str]] = field(default_factory=dict)

    def line(self, method: str) -> dict:
        """matplotlib keywords of a method's line (a method not planned: grey, dotted)."""
        colour, style = self.lines.get(method, ("#7f7f7f", ":"))
        return {"color": colour, "ls": style}


def figure_plan(methods, families: dict[str, str] | None = None, matched: dict[str, str] | None = None
                ) -> FigurePlan:
    """The FigurePlan of a study's methods, their query-rule families (method -> query_family) and its
    budget-matched variants (method -> the method matched)."""
    return FigurePlan(figure_panels(methods, families or {}, matched or {}), method_lines(methods, matched))
