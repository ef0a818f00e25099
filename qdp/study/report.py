"""The replication report: one self-contained HTML page (figures inlined, no server, no network).

It reads like a results section: what replicated, in words, then each claim with its figure, then each
task's figures and numbers, the cross-task statistics, and last (folded) the per-seed table and the
configuration.
"""

from __future__ import annotations

import base64
import html
import json
import math
from pathlib import Path

import pandas as pd

from qdp import files
from qdp.study.analysis import METHOD_LABELS as METHODS
from qdp.study.claims import LACK, MIN_SEEDS, waits_on_budget

TASKS = {"pendulum": "Pendulum", "lunarlander": "LunarLander (continuous)",
         "bipedal_hardcore": "BipedalWalker hardcore", "walker2d": "Walker2d"}
PAPER_FIGURES = {"pendulum": (4, 5, 6), "lunarlander": (8, 9, 10), "bipedal_hardcore": (12, 13, 14),
                 "walker2d": (16, 17, 18)}
"""The paper's reward, success-rate and suggestion figure of each task."""
FIGURE_KINDS = ("reward", "success", "suggestions", "reward_steps", "return_vs_advice")
CAPTIONS = {"reward_steps": "The reward curves against env steps instead of episodes (seeds that ran longer "
                            "episodes reach fewer of them in the same steps)."}
"""Captions of figures that have no caption file of their own."""
VERDICTS = {"reproduced": "#d7f0d7", "not reproduced": "#f6d5d5", "not enough budget/seeds to say": "#f3ecd0",
            "not run in this profile": "#eeeeee"}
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
}
"""Readable names for the tables' columns."""
PERCENT = {"success_rate", "success_rate_mean", "success_rate_std"}
INTEGER = {"seeds", "seed", "episodes", "steps", "advice_total", "queries_total", "monitoring_steps",
           "advice_total_mean", "advice_total_std", "episodes_mean", "episodes_std", "convergence", "last_advice",
           "last_advice_episode_mean", "last_advice_episode_std"}
STYLE = (
    "body{font-family:system-ui,sans-serif;max-width:1150px;margin:auto;padding:1em 1.5em;color:#222;line-height:1.4}"
    "h1{font-size:1.6em}h2{margin-top:1.6em;border-bottom:1px solid #ddd}"
    "table{border-collapse:collapse;font-size:13px;margin:.5em 0}td,th{border:1px solid #ccc;padding:3px 7px}"
    "th{background:#f3f3f3;text-align:left}td.n{text-align:right;font-variant-numeric:tabular-nums}"
    ".grid{display:flex;flex-wrap:wrap;gap:10px}figure{margin:0;width:48%}figure img{width:100%}"
    "figcaption{font-size:12px;color:#444}details{margin:1em 0}summary{cursor:pointer;font-weight:600}"
    "pre{background:#f6f6f6;padding:8px;overflow:auto;font-size:12px}.summary{font-size:1.1em}"
    ".badge{padding:1px 6px;border-radius:3px;white-space:nowrap}"
)


def number(value, column: str = "") -> str:
    """A cell as a reader wants it: thousands separated, percentages, 2-3 significant decimals, '–' for none."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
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


def table(frame: pd.DataFrame, columns: list[str] | None = None) -> str:
    """An HTML table with readable headers, method and task names, and formatted numbers."""
    columns = [c for c in (columns or list(frame.columns)) if c in frame.columns]
    head = "".join(f"<th>{html.escape(COLUMNS.get(c, c))}</th>" for c in columns)
    rows = []
    for _, row in frame.iterrows():
        cells = []
        for c in columns:
            value = row[c]
            if c in ("method", "versus") and isinstance(value, str):
                cells.append(f"<td>{html.escape(METHODS.get(value, value))}</td>")
            elif c == "task" and isinstance(value, str):
                cells.append(f"<td>{html.escape(TASKS.get(value, value))}</td>")
            elif isinstance(value, str):
                cells.append(f"<td>{html.escape(value)}</td>")
            else:
                cells.append(f"<td class='n'>{number(value, c)}</td>")
        rows.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"


def figure_anchor(task: str, kind: str) -> str:
    return f"fig-{task}-{kind}"


def claim_figure(claim: pd.Series) -> tuple[str, str]:
    """(label, anchor) of the figure a claim is read from."""
    task, source = claim["task"], str(claim["source"])
    numbers = PAPER_FIGURES.get(task, ())
    if source.startswith("Fig. ") and source[5:].isdigit() and int(source[5:]) in numbers:
        kind = ("reward", "success", "suggestions")[numbers.index(int(source[5:]))]
        return source, figure_anchor(task, kind)
    kind = "suggestions" if claim.get("metric") == "advice_total" else "reward"
    return source, figure_anchor(task, kind)


def _measured(claim: pd.Series) -> str:
    """'ours [low, high]' in the claim's unit; '≥' where censored seeds make it a lower bound."""
    metric = claim.get("metric", "")
    if claim.get("verdict") == "not run in this profile" or pd.isna(claim.get("ours")):
        return "–"
    unit = metric if metric in PERCENT | INTEGER else ""
    ours, low, high = (number(claim[k], unit) for k in ("ours", "ci_low", "ci_high"))
    bound = "≥ " if claim.get("kind") == "value" and claim.get("censored", 0) else ""
    prefix = "" if claim.get("kind") == "value" else "Δ "
    return f"{prefix}{bound}{ours} [{low}, {high}]"


def _decided_by(claim) -> str:
    """What would decide an undecided claim: the seeds per method (at the measured difference and spread, 80%
    power; qdp.study.claims.seeds_to_decide), or a longer budget (qdp.study.claims.waits_on_budget)."""
    if claim.get("verdict") != LACK:
        return ""
    n = claim.get("seeds_to_decide", float("nan"))
    if n is not None and not pd.isna(n):
        return "no difference measured" if math.isinf(n) else f"~{number(n, 'seeds')} seeds"
    if waits_on_budget(claim.get("kind"), claim):
        return "a longer budget"
    return f"≥ {MIN_SEEDS} seeds"


def claims_table(claims: pd.DataFrame, anchors: set[str]) -> str:
    """The claims with their figure linked where the report shows it (`anchors`)."""
    head = ("<tr><th>Claim</th><th>Figure</th><th>Paper</th><th>Measured [95% interval]</th><th>Seeds</th>"
            "<th>Censored</th><th>Verdict</th><th>Would be decided by</th></tr>")
    rows = []
    for _, claim in claims.iterrows():
        label, anchor = claim_figure(claim)
        link = f"<a href='#{anchor}'>{html.escape(label)}</a>" if anchor in anchors else html.escape(label)
        paper = claim.get("paper_value")
        paper = "–" if paper is None or pd.isna(paper) else number(paper, claim.get("metric", ""))
        verdict = str(claim["verdict"])
        colour = VERDICTS.get(verdict, "#fff")
        censored = claim.get("censored", 0)
        rows.append(
            f"<tr><td>{html.escape(str(claim['text']))}</td><td>{link}</td>"
            f"<td class='n'>{paper}</td><td class='n'>{html.escape(_measured(claim))}</td>"
            f"<td class='n'>{number(claim.get('seeds'), 'seeds')}</td>"
            f"<td class='n'>{number(censored, 'seeds') if censored else ''}</td>"
            f"<td><span class='badge' style='background:{colour}'>{html.escape(verdict)}</span></td>"
            f"<td>{html.escape(_decided_by(claim))}</td></tr>")
    return f"<table><thead>{head}</thead><tbody>{''.join(rows)}</tbody></table>"


def summary_words(claims: pd.DataFrame) -> str:
    """How many claims reproduced, did not, and could not be decided, in words (overall and per task)."""
    ran = claims[claims["verdict"] != "not run in this profile"]
    def counts(part):
        got = part["verdict"].value_counts()
        return (int(got.get("reproduced", 0)), int(got.get("not reproduced", 0)),
                int(got.get(LACK, 0)))
    yes, no, open_ = counts(ran)
    paper = ran[ran["source"] != "extension"]
    p_yes, p_no, p_open = counts(paper)
    lines = [f"<p class='summary'>Of the <b>{len(paper)}</b> claims of the paper checked here, <b>{p_yes}</b> "
             f"reproduced, <b>{p_no}</b> did not, and <b>{p_open}</b> could not be decided with this study's "
             f"budget and seeds.</p>"]
    if p_open:
        wants = [_decided_by(claim) for _, claim in paper[paper["verdict"] == LACK].iterrows()]
        budget = sum(w == "a longer budget" for w in wants)
        lines.append(f"<p>Of the undecided, {budget} wait on a longer budget (seeds still unconverged or still "
                     f"advised when it ended) and {len(wants) - budget} on more seeds or show no difference "
                     f"(the claims table's last column says which).</p>")
    if len(ran) > len(paper):
        e_yes, e_no, e_open = yes - p_yes, no - p_no, open_ - p_open
        lines.append(f"<p>Beyond the paper ({len(ran) - len(paper)} rows marked <i>extension</i>: random asking "
                     f"with QDP-HRL's advice budget): {e_yes} hold, {e_no} do not, {e_open} undecided.</p>")
    items = []
    for task in dict.fromkeys(ran["task"]):
        t_yes, t_no, t_open = counts(paper[paper["task"] == task])
        items.append(f"<li>{html.escape(TASKS.get(task, task))}: {t_yes} reproduced, {t_no} not, "
                     f"{t_open} undecided</li>")
    not_run = len(claims) - len(ran)
    tail = f"<p>{not_run} claims concern tasks or methods this profile did not run.</p>" if not_run else ""
    return "".join(lines) + f"<ul>{''.join(items)}</ul>" + tail


def _figure(path: Path, caption: str, anchor: str = "") -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode()
    ident = f" id='{anchor}'" if anchor else ""
    return (f'<figure{ident}><img alt="{html.escape(Path(path).name)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def aggregates_words(aggregates: pd.DataFrame, tasks: list[str]) -> str:
    """What the cross-task aggregates cover, naming any task left out because its expert does not beat the random
    policy (its `tasks` column: the tasks aggregated, space-separated; absent in tables of older runs)."""
    if "tasks" not in aggregates.columns:
        return "<p>Final expert-normalised scores over the seeds that ran on every task (rliable).</p>"
    if aggregates.empty:
        return ("<p><b>No cross-task aggregate</b>: no task has both an expert that beats the random policy (see "
                "Experts) and seeds that ran on every such task.</p>")
    covered = str(aggregates["tasks"].iloc[0]).split()
    left = [html.escape(TASKS.get(t, t)) for t in tasks if t not in covered]
    words = "<p>Final expert-normalised scores over the seeds that ran on every task (rliable)"
    if left:
        words += (f". <b>Left out: {', '.join(left)}</b>: the expert does not beat the random policy there (see "
                  "Experts), so no expert-normalised score is defined")
    return words + ".</p>"


def experts_table(experts: dict[str, dict], randoms: dict[str, dict]) -> str:
    rows = []
    for task, record in experts.items():
        random_return = randoms.get(task, {}).get("mean")
        for name in ("expert", "subexpert"):
            r = record.get(name, {})
            reached = {True: "yes", False: "no (best checkpoint)"}.get(r.get("target_reached"), "–")
            rows.append(
                f"<tr><td>{html.escape(TASKS.get(task, task))}</td><td>{name}</td>"
                f"<td class='n'>{number(r.get('eval_mean'))} ± {number(r.get('eval_std'))}</td>"
                f"<td class='n'>{number(random_return)}</td>"
                f"<td class='n'>{number(r.get('target'))}</td><td>{reached}</td>"
                f"<td class='n'>{number(r.get('step'), 'steps')}</td><td class='n'>{r.get('seed', '–')}</td>"
                f"<td><code>{html.escape(str(r.get('sha256', ''))[:12])}</code></td></tr>")
    head = ("<tr><th>Task</th><th>Policy</th><th>Eval return (raw, mean ± std)</th><th>Random policy</th>"
            "<th>Target</th><th>Reached</th>"
            "<th>Taken at step</th><th>Seed</th><th>File SHA-256</th></tr>")
    return f"<table><thead>{head}</thead><tbody>{''.join(rows)}</tbody></table>"


def build(out: Path, profile: str, tasks: list[str], figures: dict[str, Path], captions: dict[str, str],
          tables: dict[str, pd.DataFrame], experts: dict[str, dict], meta: dict,
          randoms: dict[str, dict] | None = None) -> None:
    """Write the report to `out`.

    figures: figure stem ('pendulum_reward', 'performance_profile') -> png; captions: kind -> caption;
    tables: stem of each tables/*.csv -> frame; experts, randoms: task -> expert.json / random-policy record.
    """
    claims = tables.get("claims")
    anchors = {figure_anchor(t, k) for t in tasks for k in FIGURE_KINDS if f"{t}_{k}" in figures}
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>QDP-HRL replication — {html.escape(profile)}</title><style>{STYLE}</style></head><body>",
        f"<h1>Does QDP-HRL replicate? Profile <code>{html.escape(profile)}</code></h1>",
        "<p>Luo et al., <i>Human-in-the-Loop Reinforcement Learning in Continuous-Action Space</i>, IEEE TNNLS "
        "2024, re-run with this harness. Intervals are 95% bootstrap intervals over seeds. A seed that had not "
        "converged (or was still advised) when its budget ended is <i>censored</i>: its value is known only to "
        "lie beyond its episode count, and it counts only where that is conservative. Scores are "
        "expert-normalised: (return − random policy) / (expert − random policy), both measured.</p>",
    ]
    if claims is not None:
        ran = claims["verdict"] != "not run in this profile"
        parts += ["<h2>Summary</h2>", summary_words(claims), "<h2 id='claims'>The claims, measured</h2>",
                  "<p>Each row links to the figure it is read from. Δ is the difference the claim is about "
                  "(for “A below B”: B − A).</p>", claims_table(claims[ran], anchors)]
        if not ran.all():
            parts += ["<details><summary>Claims on tasks or methods this profile did not run</summary>",
                      claims_table(claims[~ran], anchors), "</details>"]
    summary = tables.get("summary")
    for task in tasks:
        parts.append(f"<h2 id='task-{task}'>{html.escape(TASKS.get(task, task))}</h2>")
        if summary is not None:
            parts.append(table(summary[summary["task"] == task], [
                "method", "seeds", "final_return_mean", "final_return_std", "success_rate_mean", "advice_total_mean",
                "last_advice_episode_mean", "episodes_mean"]))
        shown = [(kind, figures[f"{task}_{kind}"]) for kind in FIGURE_KINDS if f"{task}_{kind}" in figures]
        parts.append("<div class='grid'>" + "".join(
            _figure(path, captions.get(kind, CAPTIONS.get(kind, kind.replace("_", " "))), figure_anchor(task, kind))
            for kind, path in shown) + "</div>")
    parts.append("<h2>Across tasks</h2>")
    if "aggregates" in tables:
        parts += [aggregates_words(tables["aggregates"], tasks), table(tables["aggregates"].drop(columns="tasks",
                                                                                              errors="ignore"))]
    if "probability_of_improvement" in tables:
        parts += ["<h3>Probability of improvement</h3>", table(tables["probability_of_improvement"])]
    parts.append("<div class='grid'>" + "".join(
        _figure(figures[name], captions.get(name, name.replace("_", " ")), f"fig-{name}")
        for name in ("performance_profile", "sample_efficiency") if name in figures) + "</div>")
    if "human_cost" in tables:
        parts += ["<h2>Human cost</h2>", "<p>Advice given, steps during which the return gate was open (a "
                  "person had to watch), and the final return gained over TD3 per piece of advice.</p>",
                  table(tables["human_cost"])]
    parts += ["<h2>Experts</h2>", experts_table(experts, randoms or {})]
    if "per_seed" in tables:
        parts += ["<details><summary>Per seed (every run)</summary>", table(tables["per_seed"]), "</details>"]
    if "sample_efficiency" in tables:
        parts += ["<details><summary>Sample-efficiency curve (numbers)</summary>", table(tables["sample_efficiency"]),
                  "</details>"]
    parts += ["<details><summary>Configuration, versions, revision</summary>",
              f"<pre>{html.escape(json.dumps(meta, indent=1, sort_keys=True, default=str))}</pre></details>",
              "</body></html>"]
    files.write_text(Path(out), "\n".join(parts))
