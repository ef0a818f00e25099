"""docs/zoo.md's two tables of one task, in Markdown, from the cells committed so far: the cells table (seeds,
advised steps per seed, median context switches, last-10-episode training return: scripts/lab/interim_cells.py's
numbers) and the frontier table (each method's query rule, advice, switches and its final score minus TD3's, paired
over the seeds both have, with the 95% t interval: scripts/lab/seed_pairing.py's rows `<method>` vs `td3`).
tests/test_zoo_docs.py recomputes the tables quoted in docs/zoo.md the same way, so what this prints is what it
accepts.

Usage: python scripts/lab/zoo_tables.py [--study zoo] [--task lunarlander] [--window 10] [--write]
(--write: replace the task's two tables in docs/zoo.md, each the first table after its HEADINGS line, instead of
printing them; the prose around them is left to the reader)
"""

import argparse
import math

import pandas as pd
from interim_cells import committed_logs, per_seed
from seed_pairing import committed_metrics, pairing_table

from qdp.files import ROOT
from qdp.study.claims import READINGS
from qdp.study.layout import query_family

HEADINGS = {"pendulum": ("What is in (committed), per cell", "## Pendulum's frontier"),
            "lunarlander": ("What is in on LunarLander (committed), per cell", "## LunarLander's frontier")}
"""The line of docs/zoo.md that each task's (cells, frontier) table follows."""


def _minus(text: str) -> str:
    return text.replace("-", "−")


def _range(low: float, high: float, sep: str = "–") -> str:
    return _minus(f"{low:.0f}" if low == high else f"{low:.0f}{sep}{high:.0f}")


def _median(values: pd.Series) -> str:
    value = values.median()
    return f"{value:.0f}" if value == int(value) else f"{value:.1f}"


def _seeds(seeds: pd.Series) -> str:
    seeds = sorted(seeds)
    if seeds == list(range(seeds[0], seeds[-1] + 1)):
        return _range(seeds[0], seeds[-1])
    return ", ".join(map(str, seeds))


def cells_table(cells: pd.DataFrame, order: list[str], budgets: dict[str, int | None]) -> list[str]:
    """The cells table's lines: one row per committed method, in the study's order."""
    lines = ["| cell | seeds | advice per seed | switches (median) | last-10 return: median (range) |",
             "|---|---|---|---|---|"]
    for method in [m for m in order if m in set(cells["method"])]:
        run = cells[cells["method"] == method]
        cap = f" ({budgets[method]})" if budgets.get(method) and method.startswith("qdp-cap") else ""
        final = run["final_return"]
        lines.append(f"| `{method}`{cap} | {_seeds(run['seed'])} | {_range(run['advice'].min(), run['advice'].max())}"
                     f" | {_median(run['switches'])} | {_minus(f'{round(final.median()):d}')} "
                     f"({_range(round(final.min()), round(final.max()), ' … ')}) |")
    return lines


def _signed(value: float) -> str:
    return _minus(f"{value:+.3f}")


def frontier_table(cells: pd.DataFrame, gaps: pd.DataFrame, order: list[str], rules: dict[str, str]) -> list[str]:
    """The frontier table's lines: every method but TD3, grouped by rule (QDP first, then random asking, then the
    others in the study's order), each group in order of mean advice; a method without TD3 seeds to pair with shows
    its score gap as '—'."""
    lines = ["| rule | method | advice per seed | switches (median) | score − TD3's [95%] |", "|---|---|---|---|---|"]
    methods = [m for m in order if m in set(cells["method"]) and m != "td3"]
    families = list(dict.fromkeys(["qdp", "random", *(rules[m] for m in methods)]))
    advice = cells.groupby("method")["advice"].mean()
    gaps = gaps.set_index("method") if len(gaps) else pd.DataFrame()
    for family in families:
        for method in sorted((m for m in methods if rules[m] == family), key=lambda m: advice[m]):
            run = cells[cells["method"] == method]
            if method in gaps.index:
                row = gaps.loc[method]
                low, high = row["paired_low"], row["paired_high"]
                score = _signed(row["difference"]) + ("" if math.isnan(low) else
                                                       f" [{_signed(low)}, {_signed(high)}]")
            else:
                score = "—"
            lines.append(f"| {family} | `{method}` | {_range(run['advice'].min(), run['advice'].max())} | "
                         f"{_median(run['switches'])} | {score} |")
    return lines


def tables(study_name: str, task: str, window: int = 10,
           only: dict[str, list[int]] | None = None) -> tuple[list[str], list[str]]:
    """The task's cells table and frontier table (Markdown lines) from its committed cells; `only` (method -> seeds):
    from just those (the tables as they were quoted, while the study committed more)."""
    logs = committed_logs(study_name, task)
    if not logs:
        raise SystemExit(f"no committed cells under results/{study_name}/{task}/")
    cells = per_seed(logs, window)
    study, metrics = committed_metrics(study_name, task)
    if only is not None:
        keep = {(m, s) for m, seeds in only.items() for s in seeds}
        cells, metrics = (frame[[(m, s) in keep for m, s in zip(frame["method"], frame["seed"])]]
                          for frame in (cells, metrics))
    configs = {m: study.run_config(m, task) for m in study.methods}
    rules = {m: query_family(c.advice.gate, c.advice.advisor) for m, c in configs.items()}
    budgets = {m: c.advice.advice_budget for m, c in configs.items()}
    have = set(metrics["method"])
    gaps = pairing_table(metrics, [(m, "td3") for m in study.methods if m != "td3" and m in have and "td3" in have],
                         READINGS["final_score"][0][1])
    return cells_table(cells, study.methods, budgets), frontier_table(cells, gaps, study.methods, rules)


def replace_table(text: str, heading: str, lines: list[str]) -> str:
    """`text` with the first Markdown table after the line starting `heading` replaced by `lines`."""
    if heading not in text:
        raise SystemExit(f"docs/zoo.md has no line '{heading}' to put the table after")
    start = text.index("\n|", text.index(heading)) + 1
    end = start
    while end < len(text) and text.startswith("|", end):
        end = text.find("\n", end) + 1 or len(text)
    return text[:start] + "\n".join(lines) + "\n" + text[end:]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", default="zoo")
    parser.add_argument("--task", default="pendulum")
    parser.add_argument("--window", type=int, default=10)
    parser.add_argument("--write", action="store_true", help="replace the tables in docs/zoo.md")
    args = parser.parse_args()
    cells, frontier = tables(args.study, args.task, args.window)
    if not args.write:
        print("\n".join(cells) + "\n\n" + "\n".join(frontier))
        return
    if args.task not in HEADINGS:
        raise SystemExit(f"docs/zoo.md has no tables of '{args.task}' (it has {', '.join(HEADINGS)})")
    doc = ROOT / "docs" / "zoo.md"
    text = doc.read_text()
    for heading, lines in zip(HEADINGS[args.task], (cells, frontier)):
        text = replace_table(text, heading, lines)
    doc.write_text(text)
    print(f"{doc.relative_to(ROOT)}: {args.task}'s two tables rewritten ({len(cells) - 2} cells)")


if __name__ == "__main__":
    main()
