"""HTML tables and numbers as the report writes them: a value's format by column, a frame as a table, the still-advised
cell (qdp.study.report assembles the page)."""

from __future__ import annotations

import html
import math

import pandas as pd

from qdp.study.answer import TASK_NAMES
from qdp.study.claims import EVALS_WORDS, TAIL_WORDS
from qdp.study.runs import METHOD_LABELS, STILL_ADVISING

COLUMNS = {
    "task": "Task", "method": "Method", "seeds": "Seeds", "seed": "Seed", "episodes": "Episodes",
    "steps": "Env steps", "final_return_mean": "Training return at the end", "final_return_std": "± std",
    "success_rate_mean": "Success rate", "success_rate_std": "± std", "advice_total_mean": "Advice (steps)",
    "advice_total_std": "± std", "episodes_mean": "Episodes", "episodes_std": "± std",
    "last_advice_episode_mean": "Last advised episode", "last_advice_episode_std": "± std",
    "convergence": "Converged at episode", "last_advice": "Last advised episode", "advice_total": "Advice (steps)",
    "queries_total": "Queries", "success_rate": "Success rate", "monitoring_steps": "Steps watched",
    "final_return": "Final eval return", "final_score": "Final score", "return_gain_vs_td3": "Return gain vs TD3",
    "gain_per_advice": "Gain per advice", "metric": "Statistic", "value": "Value", "ci_low": "95% low",
    "ci_high": "95% high", "versus": "Versus", "probability": "P(QDP-HRL better)", "step": "Budget fraction",
    "convergence_first": "First crossing (episode)", "convergence_first_steps": "First crossing (env step)",
    "convergence_eval": "First evaluation above (episode)", "evaluations": "Evaluations",
    "final_score_last3": f"Final score ({EVALS_WORDS} evals)", "final_return_train": f"Training return, {TAIL_WORDS}",
    "final_score_train": "Final score (training)", "switches_total": "Context switches",
    "final_advice_share": f"Advised share, {TAIL_WORDS}",
}
"""Readable names for the tables' columns."""


PERCENT = {"success_rate", "success_rate_mean", "success_rate_std"}


INTEGER = {"seeds", "seed", "episodes", "steps", "advice_total", "queries_total", "monitoring_steps",
           "advice_total_mean", "advice_total_std", "episodes_mean", "episodes_std", "convergence", "last_advice",
           "last_advice_episode_mean", "last_advice_episode_std", "convergence_first", "convergence_first_steps",
           "convergence_eval", "evaluations", "switches_total"}


def number(value, column: str = "") -> str:
    """A cell as a reader wants it: thousands separated, percentages, 2-3 significant decimals, '—' for none."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if isinstance(value, str):
        return value
    value = float(value)
    if column in PERCENT:
        return f"{100 * value:.0f}%"
    if column in INTEGER or abs(value) >= 100:
        return f"{value:,.0f}"
    if abs(value) >= 10:
        return f"{value:.1f}"
    return f"{value:.2f}"


def table(frame: pd.DataFrame, columns: list[str] | None = None, headers: dict[str, str] | None = None,
          numeric: frozenset[str] = frozenset()) -> str:
    """An HTML table with readable headers (`headers`, else COLUMNS), method and task names, formatted numbers;
    text cells of the `numeric` columns (numbers already written out, e.g. with an interval) align as numbers."""
    columns = [c for c in (columns or list(frame.columns)) if c in frame.columns]
    headers = headers or COLUMNS
    head = "".join(f"<th>{html.escape(headers.get(c, c))}</th>" for c in columns)
    rows = []
    for _, row in frame.iterrows():
        cells = []
        for c in columns:
            value = row[c]
            if c in STILL_ADVISED and _still_advised(row, c):
                cells.append(_still_advised_cell(row))
            elif c in STILL_ADVISED and row.get(STILL_ADVISED[c]) == 0:
                cells.append("<td class='n' title='this method asks for no advice'>—</td>")
            elif c in ("method", "versus") and isinstance(value, str):
                cells.append(f"<td>{html.escape(METHOD_LABELS.get(value, value))}</td>")
            elif c == "task" and isinstance(value, str):
                cells.append(f"<td>{html.escape(TASK_NAMES.get(value, value))}</td>")
            elif isinstance(value, str):
                aligned = " class='n'" if c in numeric else ""
                cells.append(f"<td{aligned}>{html.escape(value)}</td>")
            else:
                cells.append(f"<td class='n'>{number(value, c)}</td>")
        rows.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"


STILL_ADVISED = {"last_advice_episode_mean": "advice_total_mean", "last_advice": "advice_total"}
"""Last-advised-episode columns -> their row's advice column: NaN there means a seed was still advised at its end."""


def _still_advised(row, column: str) -> bool:
    value, advice = row[column], row.get(STILL_ADVISED[column])
    return (isinstance(value, float) and math.isnan(value) and advice is not None and not pd.isna(advice)
            and advice > 0)


def _still_advised_cell(row) -> str:
    """'still advised', and on a method's row how many of its seeds were."""
    still, seeds = row.get("still_advised_seeds"), row.get("seeds")
    words = "still advised"
    if still is not None and not pd.isna(still) and seeds is not None and not pd.isna(seeds):
        words = f"still advised on {int(still)} of {int(seeds)} seeds"
    tail = f"{1 - STILL_ADVISING:.0%}"
    return f"<td class='n' title='advised in the last {tail} of its episodes: not stopped'>{words}</td>"
