"""The replication report: one self-contained HTML page (figures inlined, no server, no network).

It reads like a results section: what replicated, in words, then each claim with its figure, then each
task's figures and numbers, the cross-task statistics, and last (folded) the per-seed table and the
configuration. This module assembles the page; its words are qdp.study.words', the claims table
qdp.study.claims_table's, numbers and tables qdp.study.html_tables', the frontier's statistics qdp.study.tables'.
"""

from __future__ import annotations

import base64
import html
import struct
from pathlib import Path

import pandas as pd

from qdp import files
from qdp.study import answer
from qdp.study.answer import TASK_NAMES, cell_record
from qdp.study.claims import EVALS_WORDS, TAIL_WORDS
from qdp.study.claims_table import Later, claims_table, figure_anchor
from qdp.study.design import StudyConfig
from qdp.study.html_tables import COLUMNS, number, table
from qdp.study.layout import CROSS_TASK_FIGURES, DPI, FIGURE_KINDS
from qdp.study.runs import METHOD_LABELS
from qdp.study.tables import FRONTIER_HEADERS, frontier_frame
from qdp.study.words import (
    EXTENSIONS,
    TITLE,
    _counts,
    _paired,
    aggregates_words,
    budget_words,
    caveats,
    summary_words,
    task_caption,
)

TASKS = TASK_NAMES  # (qdp.study.answer spells the tasks' display names once)
EARLY_TITLE = "How do the methods start? (an early-phase run, not a replication)"
"""The heading of a study with the default title whose every task is an early phase (answer.study_kind)."""
CAPTIONS = {"final_score": "Final expert-normalised score of every seed under each reading: the mean raw return of "
                           f"the {TAIL_WORDS} of training episodes (primary, dots), the last evaluation (crosses) "
                           f"and the mean of the {EVALS_WORDS} evaluations (triangles), in each method's colour; bars "
                           "are means. The "
                           "final-score claims are read here.",
            "frontier": "Final score against advice spent: small points are seeds, large ones a method's means; "
                        "the methods of one query rule (and advisor) are joined in order of advice, each named by "
                        "its mean, so a rule is a curve across its budgets (the advice-efficiency frontier). Top: "
                        "the training-curve reading (the claims' primary one), which counts the steps the expert "
                        "flew while the return gate was open; below it, where runs were evaluated, the agent alone "
                        f"(the mean of its {EVALS_WORDS} deterministic evaluations, no advice).",
            "reward_steps": "The reward curves against env steps instead of episodes (seeds that ran longer "
                            "episodes reach fewer of them in the same steps)."}
"""Captions of figures that have no caption file of their own."""
PAGE_PX = 1102
"""The page's content width (CSS px: STYLE's max-width 1150 less 1.5em padding each side); a figure is shown at
its drawn width (PNG pixels / figures.DPI inches, 96 CSS px an inch) as a share of it, at most the whole width, so
the figures' point sizes are the page's (two half-page figures and the grid's gap fill a row)."""
STYLE = (
    "dl{display:grid;grid-template-columns:max-content auto;gap:2px 12px;font-size:14px}dt{font-weight:600}dd{margin:0}"
    "body{font-family:system-ui,sans-serif;max-width:1150px;margin:auto;padding:1em 1.5em;color:#222;line-height:1.4}"
    "h1{font-size:1.6em}h2{margin-top:1.6em;border-bottom:1px solid #ddd}"
    "table{border-collapse:collapse;font-size:13px;margin:.5em 0}td,th{border:1px solid #ccc;padding:3px 7px}"
    "th{background:#f3f3f3;text-align:left}td.n{text-align:right;font-variant-numeric:tabular-nums}"
    ".grid{display:flex;flex-wrap:wrap;gap:10px}figure{margin:0}figure img{width:100%}"
    "figcaption{font-size:12px;color:#444}details{margin:1em 0}summary{cursor:pointer;font-weight:600}"
    "pre{background:#f6f6f6;padding:8px;overflow:auto;font-size:12px}.summary{font-size:1.1em}"
    ".badge{padding:1px 6px;border-radius:3px;white-space:nowrap}"
    ".intervals td.n{white-space:nowrap}"  # a value and its interval on one line
    ".scroll{overflow-x:auto}"  # a table wider than the page scrolls inside it, not the page
)


HUMAN_COST = {"task": "Task", "method": "Method", "seeds": "Seeds", "prompts": "Queries by the rule (mean per seed)",
              "switches": "Context switches (not prompted, then prompted)",
              "advice_total": "Advised steps", "last_advice": "Last advised episode",
              "monitoring_steps": "Steps a person watched (gate open)",
              "watch_min_at_render_rate": "Minutes watched at the render rate",
              "final_return": "Final eval return", "return_gain_vs_td3": "Return gain over TD3",
              "gain_per_advice": "Gain per advised step"}
"""The human-cost table's headers in words."""


def human_cost_table(frame: pd.DataFrame) -> str:
    """The human-cost table with words for headers and '—' where a column does not apply (a method that asks for
    nothing watches nothing), 'not recorded' where an advised method's runs predate the context-switch count (a
    sentence instead of the column where no run has it); gains per advice with two significant digits (not '-0.00').
    """
    frame = frame.copy()
    silent = frame["advice_total"].fillna(0).eq(0) if "advice_total" in frame else pd.Series(False, frame.index)
    note = ""
    if "switches" in frame and frame["switches"].isna().all():  # a column of 'not recorded' only: a sentence
        frame = frame.drop(columns="switches")
        note = "<p>Context switches: not recorded (these runs' logs predate the count).</p>"
    if "switches" in frame:
        frame["switches"] = frame["switches"].astype(object).where(frame["switches"].notna() | silent, "not recorded")
    for column in ("prompts", "switches", "advice_total", "last_advice", "monitoring_steps",
                   "watch_min_at_render_rate", "gain_per_advice"):
        if column in frame:
            frame[column] = frame[column].astype(object).where(~silent, "—")
    if "gain_per_advice" in frame:
        frame["gain_per_advice"] = [v if isinstance(v, str) else ("—" if pd.isna(v) else f"{v:.2g}")
                                    for v in frame["gain_per_advice"]]
    if "return_gain_vs_td3" in frame:
        frame["return_gain_vs_td3"] = [("—" if m == "td3" else v) for m, v in zip(frame["method"],
                                                                                 frame["return_gain_vs_td3"])]
    return table(frame, [c for c in HUMAN_COST if c in frame.columns], HUMAN_COST) + note


def provenance(cells: dict[str, dict[str, list[dict]]], meta: dict) -> str:
    """Where the numbers come from, from each cell's own config.json: per task and method the commit(s) its
    seeds were trained at, the CPU capability, the hidden dtype and whether the update was compiled."""
    rows = []
    for task, methods in cells.items():
        for method, records in methods.items():
            described = [cell_record(r) for r in records]
            cell = "".join(f"<td>{html.escape(', '.join(sorted({d[k] for d in described})))}</td>"
                           for k in ("commit", "cpu", "dtype", "compile", "steps"))
            name = html.escape(METHOD_LABELS.get(method, method))
            rows.append(f"<tr><td>{html.escape(TASKS.get(task, task))}</td><td>{name}</td>"
                        f"<td class='n'>{len(records)}</td>{cell}</tr>")
    head = ("<tr><th>Task</th><th>Method</th><th>Seeds</th><th>Trained at commit</th><th>CPU</th><th>Hidden dtype</th>"
            "<th>Compiled update</th><th>Env steps per seed</th></tr>")
    return (f"<p>Report built at <code>{html.escape(str(meta.get('git', 'unknown')))}</code>. Each row from the "
            "cells' own <code>config.json</code>.</p>"
            f"<table><thead>{head}</thead><tbody>{''.join(rows)}</tbody></table>")


def changed_folders(paths: list[str], shown: int = 6) -> str:
    """Modified paths as a reader takes them in: a run's files as its study/task folder (results/<study>/<task>),
    other paths as they are; at most `shown`, then how many more."""
    folders = sorted({"/".join(p.split("/")[:3]) if p.startswith("results/") else p for p in paths})
    more = f" and {len(folders) - shown} more" if len(folders) > shown else ""
    return ", ".join(folders[:shown]) + more


def modified_tree_warning(meta: dict, cells: dict) -> str:
    """A first-lines warning where the report or any cell was built from a modified tree ('-dirty'), with the
    modified paths where the cells' records name them (`git_changes`; older records do not)."""
    dirty = []
    for task, methods in cells.items():
        for method, records in methods.items():
            modified = [r for r in records if str(r.get("git", "")).endswith("-dirty")]
            if modified:
                paths = sorted({p for r in modified for p in r.get("git_changes") or []})
                said_paths = ", ".join(paths) if paths else "modified paths not recorded"
                dirty.append(f"{task}/{method} ({said_paths})")
    said = []
    if str(meta.get("git", "")).endswith("-dirty"):
        where = changed_folders(meta.get("git_changes") or [])
        said.append("this report was <b>built from a modified tree</b> (uncommitted changes"
                    + (f" in {html.escape(where)}" if where else "")
                    + ": no single commit holds all its tables were computed from)")
    if dirty:
        said.append(f"cells trained from a modified tree (code that differed from its recorded commit, so the commit "
                    f"alone may not reproduce them; the paths changed are named): {html.escape(', '.join(dirty))}")
    return f"<p style='background:#f6d5d5;padding:6px'>Warning: {'; '.join(said)}.</p>" if said else ""


def shown_width(png: bytes) -> float:
    """The share of the page's width (percent) a figure takes at its drawn size (PAGE_PX), at most 100."""
    if png[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG file")
    pixels = struct.unpack(">I", png[16:20])[0]  # IHDR's width
    return min(100.0, pixels / DPI * 96 / PAGE_PX * 100)


def _figure(path: Path, caption: str, anchor: str = "") -> str:
    """A figure inlined at its drawn width (shown_width)."""
    png = Path(path).read_bytes()
    try:
        width = shown_width(png)
    except ValueError as err:
        raise ValueError(f"figure {path}: {err}") from None
    data = base64.b64encode(png).decode()
    ident = (f" id='{anchor}'" if anchor else "") + f" style='width:{width:.1f}%'"
    return (f'<figure{ident}><img alt="{html.escape(Path(path).name)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def frontier_numbers(per_seed: pd.DataFrame | None, task: str) -> str:
    """`frontier_frame` as the task section's folded table; '' where it has no rows."""
    frame = frontier_frame(per_seed, task)
    if frame.empty:
        return ""
    return ("<details><summary>The frontier in numbers</summary><p>Means over seeds with 95% t intervals; the final "
            f"score is the frontier's ({TAIL_WORDS} of training episodes, expert-normalised), which counts the "
            "steps the expert flew where the return gate was still open (their share is given); the agent alone is its "
            "deterministic evaluations, without advice. Differences from TD3's are taken seed by seed (same initial "
            "weights and reset seeds), which removes what the seed sets.</p>"
            + "<div class='intervals'>"
            + table(frame, headers=FRONTIER_HEADERS, numeric=frozenset(FRONTIER_HEADERS) - {"method"})
            + "</div></details>")


def aggregates_table(aggregates: pd.DataFrame) -> str:
    """The rliable aggregates, one row per method and a column per statistic ('1.015 [1.003, 1.029]': value and 95%
    interval), with three decimals (normalised scores near the expert's differ in the third)."""
    three = lambda v: "—" if pd.isna(v) else f"{v:z.3f}"  # noqa: E731
    if aggregates.empty or not {"method", "metric", "value", "ci_low", "ci_high"} <= set(aggregates.columns):
        shown = aggregates.drop(columns="tasks", errors="ignore")
        scores = [c for c in ("value", "ci_low", "ci_high") if c in shown]
        return table(shown.assign(**{c: shown[c].map(three) for c in scores}), numeric=frozenset(scores))
    cells = aggregates.assign(cell=[three(v) if pd.isna(lo) else f"{three(v)} [{three(lo)}, {three(hi)}]"
                                    for v, lo, hi in aggregates[["value", "ci_low", "ci_high"]].itertuples(False)])
    wide = cells.pivot(index="method", columns="metric", values="cell")
    wide = wide.loc[list(dict.fromkeys(cells["method"])), list(dict.fromkeys(cells["metric"]))].reset_index()
    names = {m: f"{m[:1].upper()}{m[1:]} [95%]" for m in wide.columns if m != "method"}
    return table(wide.fillna("—"), headers=COLUMNS | names, numeric=frozenset(names))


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


def config_table(config: dict) -> str:
    """The study configuration as key / value rows (nested mappings flattened to dotted keys), not raw JSON."""
    def flat(prefix, value):
        if isinstance(value, dict) and value:
            for key, inner in value.items():
                yield from flat(f"{prefix}.{key}" if prefix else str(key), inner)
        else:
            yield prefix, value
    rows = "".join(f"<tr><td><code>{html.escape(k)}</code></td><td>{html.escape(_plain(v))}</td></tr>"
                   for k, v in flat("", config))
    return f"<table><thead><tr><th>Key</th><th>Value</th></tr></thead><tbody>{rows}</tbody></table>"


GLOSSARY = "<!-- glossary -->"
"""Where the summary's glossary goes once the page it defines is written."""


def _methods(config: dict, per_seed: pd.DataFrame | None) -> list[str]:
    """The study's methods: its config's list, else those its per-seed table holds."""
    if config.get("methods"):
        return list(config["methods"])
    return list(dict.fromkeys(per_seed["method"])) if per_seed is not None and "method" in per_seed else []


def _default_title(methods: list[str], tasks: list[str]) -> str:
    """A study without a title of its own and without the paper's claims: what it ran ("TD3 and AIM-HRL on
    Hopper")."""
    def listed(words: list[str]) -> str:
        return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]

    names = [METHOD_LABELS.get(m, m) for m in methods] or ["Runs"]
    return f"{listed(names)} on {listed([TASKS.get(t, t) for t in tasks])}"


def _plain(value) -> str:
    """A configuration value as a reader writes it: a list comma-separated, a mapping as 'key: value' pairs."""
    if isinstance(value, dict):
        return "; ".join(f"{k}: {_plain(v)}" for k, v in value.items()) or "—"
    if isinstance(value, (list, tuple)):
        return ", ".join(_plain(v) for v in value) or "—"
    return "—" if value is None else str(value)


def build(out: Path, profile: str, tasks: list[str], figures: dict[str, Path], captions: dict[str, str],
          tables: dict[str, pd.DataFrame], experts: dict[str, dict], meta: dict,
          randoms: dict[str, dict] | None = None, cells: dict[str, dict[str, list[dict]]] | None = None,
          later: Later | None = None) -> None:
    """Write the report to `out`.

    figures: figure stem ('pendulum_reward', 'performance_profile') -> png; captions: kind -> caption;
    tables: stem of each tables/*.csv -> frame; experts, randoms: task -> expert.json / random-policy record;
    cells: task -> method -> the config.json record of each of its seeds (provenance); later: the follow-up
    studies' rows of this study's claims (`follow_up_rows`).
    """
    cells, later = cells or {}, later or {}
    config = meta.get("config", {})
    claims = tables.get("claims")
    if claims is not None and not (claims["verdict"] != "not run in this profile").any():
        claims = None  # the claims file's tasks or methods are none of this study's: no claim applies to it
    paper = claims is not None and ((claims["verdict"] != "not run in this profile")
                                    & (claims["source"] != "extension")).any()  # the paper's claims judged here
    title = config.get("title") or (TITLE if paper else _default_title(_methods(config, tables.get("per_seed")),
                                                                       tasks))
    early = answer.early_tasks(claims) if claims is not None else []
    judged = [] if claims is None else list(dict.fromkeys(claims.loc[claims["verdict"] != "not run in this profile",
                                                                      "task"]))  # (the summary's tasks too)
    if title == TITLE and early:  # the paper's question, asked of runs that cannot answer all of it, says so
        title = (EARLY_TITLE if set(judged) <= set(early) else
                 f"{TITLE} (an early phase on {len(early)} of {len(judged)} tasks)")
    anchors = {figure_anchor(t, k) for t in tasks for k in FIGURE_KINDS if f"{t}_{k}" in figures}
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>{html.escape(title, quote=False)} — {html.escape(profile)}</title><style>{STYLE}</style></head><body>",
        f"<h1>{html.escape(title, quote=False)} Study <code>{html.escape(profile)}</code></h1>",
        modified_tree_warning(meta, cells),
    ]
    if claims is None:
        source = html.escape(str(config.get("claims") or StudyConfig.claims))
        parts += ["<h2>Summary</h2>", f"<p class='summary'>This study judges no claims: none of those in "
                  f"<code>{source}</code> is about its tasks and methods. To have the report judge claims of its "
                  "own, give the study a claims file (<code>claims:</code> in its config; the format is "
                  "analysis/reference/paper_claims.yaml's). Below: each task's runs and figures.</p>",
                  GLOSSARY]
    if claims is not None:
        ran = claims["verdict"] != "not run in this profile"
        sign_flip = " (for a claim paired by seed, the sign-flip test's)" if _paired(claims[ran]).any() else ""
        extensions = config.get("extensions") or EXTENSIONS
        setup = answer.setup_items(cells, experts, claims[ran])
        parts += ["<h2>Summary</h2>", summary_words(claims, tables.get("per_seed"), later, extensions,
                                                    config.get("preregistration")),
                  ("<p><b>Setup</b></p><ul id='setup'>" + "".join(f"<li>{i}</li>" for i in setup) + "</ul>"
                   if setup else ""),
                  GLOSSARY,
                  caveats(claims[ran], tables.get("per_seed")),
                  ("<p>Luo et al., <i>Human-in-the-Loop Reinforcement Learning in Continuous-Action Space</i>, IEEE "
                   "TNNLS 2024, re-run with this harness. " if paper else "<p>") +
                  "A seed that had not converged (or was still advised) when "
                  "its budget ended is <i>censored</i>: its value is known only to lie beyond its episode count. "
                  "Scores are expert-normalised: (return − random policy) / (expert − random policy), both "
                  "measured.</p>",
                  "<h2 id='claims'>The claims, measured</h2>",
                  "<p>Each row links to the figure it is read from. Δ is the difference the claim is about "
                  "(for “A below B”: B − A), with its interval (95%, or 90% for the equivalence tests of 'about' "
                  f"and 'close' claims); p is the one-sided permutation test's{sign_flip}. "
                  "Hover a reading for why it is the primary one.</p>", claims_table(claims[ran], anchors, later)]
        if not ran.all():
            parts += ["<details><summary>Claims on tasks or methods this study did not run</summary>",
                      claims_table(claims[~ran], anchors), "</details>"]
    summary = tables.get("summary")
    for task in tasks:
        parts.append(f"<h2 id='task-{task}'>{html.escape(TASKS.get(task, task))}</h2>")
        if claims is not None and paper:
            part = claims[(claims["task"] == task) & (claims["source"] != "extension")]
            if len(part):
                yes, no, undecided = _counts(part)
                parts.append(f"<p>{budget_words(task, tables.get('per_seed'))}. The paper's claims here, under the "
                             f"false-discovery rule: {yes} reproduced, {no} not, {undecided} undecided.</p>")
        if summary is not None:
            parts.append(table(summary[summary["task"] == task], [
                "method", "seeds", "final_return_mean", "final_return_std", "success_rate_mean", "advice_total_mean",
                "last_advice_episode_mean", "episodes_mean"]))
        shown = [(kind, figures[f"{task}_{kind}"]) for kind in FIGURE_KINDS if f"{task}_{kind}" in figures]
        parts.append("<div class='grid'>" + "".join(
            _figure(path, task_caption(captions.get(kind, CAPTIONS.get(kind, kind.replace("_", " "))), task, kind),
                    figure_anchor(task, kind))
            for kind, path in shown) + "</div>")
        parts.append(frontier_numbers(tables.get("per_seed"), task))
    parts.append("<h2>Across tasks</h2>" if len(tasks) > 1 else "<h2>Aggregates over seeds</h2>")
    if "aggregates" in tables:
        parts += [aggregates_words(tables["aggregates"], tasks), aggregates_table(tables["aggregates"])]
    if "probability_of_improvement" in tables:
        parts += ["<h3>Probability of improvement</h3>", table(tables["probability_of_improvement"])]
    parts.append("<div class='grid'>" + "".join(
        _figure(figures[name], captions.get(name, name.replace("_", " ")), f"fig-{name}")
        for name in CROSS_TASK_FIGURES if name in figures) + "</div>")
    if "human_cost" in tables:
        parts += ["<h2>Human cost</h2>", "<p>The rule's queries (every step it asked; past an advice cap they "
                  "reach no one, and context switches count only those that do), advice given, steps during which "
                  "the return gate was open (a person had to watch), and the final return gained over TD3 per "
                  "advised step; — where it does "
                  "not apply.</p>", human_cost_table(tables["human_cost"])]
    parts += ["<h2>Experts</h2>", experts_table(experts, randoms or {})]
    parts += ["<h2 id='provenance'>Provenance</h2>", provenance(cells, meta)]
    if "per_seed" in tables:
        parts += ["<details><summary>Per seed (every run)</summary><div class='scroll'>", table(tables["per_seed"]),
                  "</div></details>"]
    if "sample_efficiency" in tables:
        parts += ["<details><summary>Sample-efficiency curve (numbers)</summary>", table(tables["sample_efficiency"]),
                  "</details>"]
    parts += ["<details><summary>Configuration, versions, revision</summary>",
              config_table(meta.get("config", {})),
              "<p>Versions the report was built with:</p><dl class='versions'>"
              + "".join(f"<dt>{html.escape(str(k))}</dt><dd>{html.escape(_plain(v))}</dd>"
                        for k, v in sorted(meta.get("versions", {}).items()))
              + f"</dl><p>Revision <code>{html.escape(str(meta.get('git', 'unknown')))}</code>.</p></details>",
              "</body></html>"]
    page = "\n".join(parts)  # the glossary defines the terms the rest of the page uses
    words = answer.glossary(_methods(config, tables.get("per_seed")), config.get("variants") or {}, tasks,
                            page.replace(GLOSSARY, ""))
    files.write_text(Path(out), page.replace(GLOSSARY, words))
