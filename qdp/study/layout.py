"""The study's names that the Snakemake rules, `qdp status` and the report all use, each spelt here once: the
figure kinds, the tables and the per-seed-group rule names. The run files' names are qdp.runfiles'.
"""

from __future__ import annotations

FIGURE_KINDS = ("reward", "final_score", "success", "suggestions", "reward_steps", "return_vs_advice", "frontier")
"""The per-task figures (`<task>_<kind>.png`), in the order the report shows them."""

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
GATE_WORDS = {"bernoulli": "random", "never": "no advice"}
"""advice.gate names as the frontier's legend and docs/zoo.md say them (the others are their own word)."""


def query_family(gate: str, advisor: str) -> str:
    """The frontier curve a method is drawn on, in words: its query rule (GATE_WORDS), and its advisor where that is
    not the expert (the sub-optimal expert's QDP-HRL is not another budget of the expert's: joined, the line would
    show the expert's effect as a budget's)."""
    rule = GATE_WORDS.get(gate, gate)
    return rule if advisor == "expert" else f"{rule}, {ADVISOR_WORDS.get(advisor, advisor)}"
