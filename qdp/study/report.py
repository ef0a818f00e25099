"""The replication report: one self-contained HTML page (figures inlined, no server, no network).

It reads like a results section: what replicated, in words, then each claim with its figure, then each
task's figures and numbers, the cross-task statistics, and last (folded) the per-seed table and the
configuration.
"""

from __future__ import annotations

import base64
import html
import math
import re
from pathlib import Path

import pandas as pd

from qdp import files
from qdp.study import answer
from qdp.study.answer import TASK_NAMES, cell_record, headlines
from qdp.study.claims import EARLY, EVALS_WORDS, LACK, MIN_SEEDS, NOMINAL_ONLY, TAIL_WORDS, paired_values
from qdp.study.design import StudyConfig
from qdp.study.layout import CROSS_TASK_FIGURES, FIGURE_KINDS
from qdp.study.runs import METHOD_LABELS, STILL_ADVISING
from qdp.study.verdicts import t_interval
from qdp.tasks import get_card

TASKS = TASK_NAMES  # (qdp.study.answer spells the tasks' display names once)
TITLE, EXTENSIONS = StudyConfig.title, StudyConfig.extensions  # config/schema.yaml's defaults: the replication's
EARLY_TITLE = "How do the methods start? (an early-phase run, not a replication)"
"""The heading of a study with the default title whose every task is an early phase (answer.study_kind)."""
PAPER_FIGURES = {"pendulum": (4, 5, 6), "lunarlander": (8, 9, 10), "bipedal_hardcore": (12, 13, 14),
                 "walker2d": (16, 17, 18)}
"""The paper's reward, success-rate and suggestion figure of each task."""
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
WIDE_FIGURES = {"frontier"}
"""Figure kinds shown the page's whole width: the frontier's legend sits beside its axes, and its points are named."""
VERDICTS = {"reproduced": "#d7f0d7", "not reproduced": "#f6d5d5", "not enough budget/seeds to say": "#f3ecd0",
            "not run in this profile": "#eeeeee", NOMINAL_ONLY: "#e8efd9", EARLY: "#dde8f3"}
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
STYLE = (
    "dl{display:grid;grid-template-columns:max-content auto;gap:2px 12px;font-size:14px}dt{font-weight:600}dd{margin:0}"
    "body{font-family:system-ui,sans-serif;max-width:1150px;margin:auto;padding:1em 1.5em;color:#222;line-height:1.4}"
    "h1{font-size:1.6em}h2{margin-top:1.6em;border-bottom:1px solid #ddd}"
    "table{border-collapse:collapse;font-size:13px;margin:.5em 0}td,th{border:1px solid #ccc;padding:3px 7px}"
    "th{background:#f3f3f3;text-align:left}td.n{text-align:right;font-variant-numeric:tabular-nums}"
    ".grid{display:flex;flex-wrap:wrap;gap:10px}figure{margin:0;width:48%}figure.wide{width:100%}figure img{width:100%}"
    "figcaption{font-size:12px;color:#444}details{margin:1em 0}summary{cursor:pointer;font-weight:600}"
    "pre{background:#f6f6f6;padding:8px;overflow:auto;font-size:12px}.summary{font-size:1.1em}"
    ".badge{padding:1px 6px;border-radius:3px;white-space:nowrap}"
    ".intervals td.n{white-space:nowrap}"  # a value and its interval on one line
    ".scroll{overflow-x:auto}"  # a table wider than the page scrolls inside it, not the page
)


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
                cells.append(f"<td>{html.escape(TASKS.get(value, value))}</td>")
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


def _seed_runs(seeds: list[int]) -> str:
    """0, 1, 2, 4, 6, 7 as '0–2, 4, 6, 7' (a run of three or more joined)."""
    runs, start = [], 0
    for i in range(1, len(seeds) + 1):
        if i == len(seeds) or seeds[i] != seeds[i - 1] + 1:
            part = seeds[start:i]
            runs += [f"{part[0]}–{part[-1]}"] if len(part) >= 3 else [str(s) for s in part]
            start = i
    return ", ".join(runs)


def seeds_out_words(text: str) -> str:
    """claims.csv's one_seed_out ('falls without a seed 0, a seed 1, a seed 2, b seed 5') as a reader takes it in:
    'falls when any of these 4 is left out: a seeds 0–2; b seed 5' (methods by their labels); one seed, 'holds'
    and the rest as they are."""
    named = re.fullmatch(r"falls without (.+)", text)
    items = [re.fullmatch(r"(.+) seed (\d+)", part) for part in named.group(1).split(", ")] if named else []
    if len(items) < 2 or not all(items):
        return text
    by_method: dict[str, list[int]] = {}
    for item in items:
        by_method.setdefault(item.group(1), []).append(int(item.group(2)))
    groups = [f"{METHOD_LABELS.get(method, method)} seed{'s' if len(seeds) > 1 else ''} {_seed_runs(sorted(seeds))}"
              for method, seeds in by_method.items()]
    return f"falls when any of these {len(items)} is left out: {'; '.join(groups)}"


def figure_anchor(task: str, kind: str) -> str:
    return f"fig-{task}-{kind}"


def claim_figure(claim: pd.Series) -> tuple[str, str]:
    """(label, anchor) of the figure a claim is read from."""
    task, source = claim["task"], str(claim["source"])
    numbers = PAPER_FIGURES.get(task, ())
    if claim.get("metric") == "final_score":  # read off the final-score figure, whichever curve the paper cites
        return source, figure_anchor(task, "final_score")
    if source.startswith("Fig. ") and source[5:].isdigit() and int(source[5:]) in numbers:
        kind = ("reward", "success", "suggestions")[numbers.index(int(source[5:]))]
        return source, figure_anchor(task, kind)
    kind = {"advice_total": "suggestions", "last_advice": "suggestions", "final_score": "final_score",
            "success_rate": "success"}.get(claim.get("metric"), "reward")
    return source, figure_anchor(task, kind)


def _difference(value, unit: str, width: float | None = None) -> str:
    """A difference or one of its bounds: as `number`, but a tenth finer in episodes, steps and percentages, so that
    a bound near zero keeps its sign and size (a mean gap of 5.5 episodes [-0.43, 11.4] is not '6 [-0, 11]'); a score
    whose interval is narrower than 0.1 (`width`) with two significant digits of that width, up to 4 decimals (a paired
    gap of -0.0028 [-0.0049, -0.0006] is not '-0.00 [-0.00, -0.00]')."""
    if value is None or pd.isna(value):
        return "—"
    value = float(value)
    if unit in PERCENT:
        return f"{100 * value:.1f}%"
    if unit in INTEGER and abs(value) < 100:
        return f"{value:.1f}"
    if not unit and width is not None and 0 < width < 0.1 and abs(value) < 10:
        return f"{value:z.{min(4, 1 - math.floor(math.log10(width)))}f}"
    return number(value, unit)


def _measured(claim: pd.Series) -> str:
    """'ours [low, high]' in the claim's unit; '≥' where censored seeds make it a lower bound."""
    metric = claim.get("metric", "")
    if claim.get("verdict") == "not run in this profile" or pd.isna(claim.get("ours")):
        return "—"
    unit = metric if metric in PERCENT | INTEGER else ""
    bounds = [claim.get(k) for k in ("ci_low", "ci_high")]
    width = (abs(bounds[1] - bounds[0]) if all(isinstance(b, (int, float)) and not pd.isna(b) for b in bounds)
             else None)
    shown = number if claim.get("kind") == "value" else lambda value, unit: _difference(value, unit, width)
    ours, low, high = (shown(claim[k], unit) for k in ("ours", "ci_low", "ci_high"))
    bound = "≥ " if claim.get("kind") == "value" and claim.get("censored", 0) else ""
    prefix = "" if claim.get("kind") == "value" else "Δ "
    level = claim.get("level")
    level = f" ({100 * level:.0f}%)" if level is not None and not pd.isna(level) else ""
    return f"{prefix}{bound}{ours} [{low}, {high}]{level}"


def _decided_by(claim) -> str:
    """What would decide an undecided claim and which way it leans (claims.csv's decided_by and leans)."""
    if claim.get("verdict") == EARLY:
        return str(claim.get("decided_by") or "")
    if claim.get("verdict") != LACK:
        return ""
    words = str(claim.get("decided_by") or "")
    leans = claim.get("leans")
    if isinstance(leans, str) and leans:
        words += f"; leans {'reproduced' if leans == 'reproduced' else 'not reproduced'}"
    return words


def _p(claim) -> str:
    """The permutation p, and beside it the family's Benjamini-Hochberg q (claims.csv q_value)."""
    p, q = claim.get("p_value"), claim.get("q_value")
    if p is None or pd.isna(p):
        return "—"
    words = f"{p:.3f}" if p >= 0.001 else "&lt; 0.001"
    if q is not None and not pd.isna(q):  # on a line of its own: the narrow column never breaks inside a number
        words += f"<br><small>q {q:.3f}</small>" if q >= 0.001 else "<br><small>q &lt; 0.001</small>"
    return f"<span style='white-space:nowrap'>{words}</span>"


def _other_readings(listed) -> str:
    """claims.csv's other_readings ("reading: verdict; ...") grouped by verdict, so that four readings that all say
    "not enough budget/seeds to say" take one line each, not four repeats of the verdict."""
    if not isinstance(listed, str) or not listed:
        return "—"
    groups: dict[str, list[str]] = {}
    for item in listed.split("; "):
        name, _, verdict = item.rpartition(": ")
        groups.setdefault(verdict, []).append(name)
    short = {LACK: "undecided"}
    return "<br>".join(f"<i>{html.escape(short.get(v, v))}</i>: {html.escape('; '.join(names))}"
                       for v, names in groups.items())


def _break_even(claim) -> str:
    p = claim.get("break_even_p")
    if p is None or pd.isna(p) or claim.get("verdict") != "reproduced":
        return ""
    return f"<br><small>Holds for PHRL's p above {p:.3f} (we ran 0.2; <a href='#caveats'>caveats</a>).</small>"


Later = dict[str, list[tuple[str, pd.Series]]]
"""A claim id of this study -> [(later study, its claims.csv row), ...]: the follow-ups that re-tested it."""


def follow_up_rows(mapping: dict[str, list[str]], claims: pd.DataFrame | None,
                   tables: dict[str, pd.DataFrame]) -> Later:
    """The rows of the config's `follow_ups` (claim id -> ['<study>/<claim id>', ...]) from the later studies'
    claims tables (`tables`: study -> its claims.csv); a claim this study lacks, a study whose table was not read,
    or an id that table lacks is a ValueError naming it (a pointer to nothing would read as a verdict)."""
    own = set() if claims is None else set(claims["id"])
    later: Later = {}
    for claim_id, refs in mapping.items():
        if claim_id not in own:
            raise ValueError(f"follow_ups: this study has no claim '{claim_id}' (its claims: {', '.join(sorted(own))})")
        for ref in refs:
            study, _, other = ref.partition("/")
            if study not in tables:
                raise ValueError(f"follow_ups.{claim_id}: reports/{study}/tables/claims.csv was not read")
            rows = tables[study][tables[study]["id"] == other]
            if rows.empty:
                raise ValueError(f"follow_ups.{claim_id}: reports/{study}/tables/claims.csv has no claim '{other}' "
                                 f"(its claims: {', '.join(tables[study]['id'].astype(str))})")
            later.setdefault(claim_id, []).append((study, rows.iloc[0]))
    return later


def _follow_up(study: str, row: pd.Series) -> str:
    """One follow-up's verdict, linked to its report (its claim's words on hover): 'confirm2: reproduced on 30 seeds,
    paired by seed: Δ 9.6 [6.2, 13.0] (95%)'."""
    paired = ", paired by seed" if str(row.get("paired")) == "True" else ""
    decided = str(row.get("headline", row.get("verdict"))) in ("reproduced", "not reproduced")
    if decided and str(row.get("robust")) == "False":  # its primary reading's verdict, not every reading's
        paired += " (its primary reading; not every reading agrees)"
    measured = _measured(row)
    measured = f": {html.escape(measured)}" if measured != "—" else ""
    return (f"<a href='../{html.escape(study)}/index.html#claims' title='{html.escape(str(row.get('text')))}'>"
            f"{html.escape(study)}</a>: {html.escape(str(row.get('headline', row.get('verdict'))))} on "
            f"{number(row.get('seeds'), 'seeds')} seeds{paired}{measured}")


def follow_up_words(claims: pd.DataFrame, later: Later, task: str) -> str:
    """The summary's words on a task's claims that later studies re-tested: this study's verdict, then each one's."""
    said = []
    for claim_id, rows in later.items():
        claim = claims[claims["id"] == claim_id].iloc[0]
        if claim["task"] != task:
            continue
        here = str(claim.get("headline", claim["verdict"]))
        here = "undecided" if here == LACK else here
        said.append(f"{html.escape(str(claim['text']))}: {html.escape(here)} here; "
                    + "; ".join(_follow_up(study, row) for study, row in rows) + ".")
    if not said:
        return ""
    return (" <i>Re-tested since</i> by later studies on fresh seeds, each with its own report (the counts are this "
            "study's): " + " ".join(said))


def claims_table(claims: pd.DataFrame, anchors: set[str], later: Later | None = None) -> str:
    """The claims with their figure linked where the report shows it (`anchors`), the primary reading's numbers,
    the permutation p, the other readings' verdicts and what would decide an undecided one."""
    head = ("<tr><th>Claim</th><th>Figure</th><th>Paper</th><th>Reading (primary)</th>"
            "<th>Measured [interval]</th><th>p</th><th>Seeds</th><th>Verdict</th><th>Other readings</th>"
            "<th>Would be decided by</th></tr>")
    rows = []
    for _, claim in claims.iterrows():
        label, anchor = claim_figure(claim)
        link = f"<a href='#{anchor}'>{html.escape(label)}</a>" if anchor in anchors else html.escape(label)
        paper = claim.get("paper_value")
        paper = "—" if paper is None or pd.isna(paper) else number(paper, claim.get("metric", ""))
        verdict = str(claim["verdict"])
        said = str(claim.get("headline", verdict)) if not pd.isna(claim.get("headline", verdict)) else verdict
        colour = VERDICTS.get(said, "#fff")
        shown = "not run in this study" if said == "not run in this profile" else said  # claims.csv's old word
        if claim.get("source") == "extension":  # a claim of this study's own holds or not; only the paper's reproduce
            shown = {"reproduced": "holds", "not reproduced": "does not hold"}.get(shown, shown)
        censored = claim.get("censored", 0)
        seeds = number(claim.get("seeds"), "seeds")
        if censored and claim.get("kind") == "value":
            seeds += f" ({number(censored, 'seeds')} censored)"
        elif censored:  # a comparison counts the censored seeds of both methods
            seeds += f" each ({number(censored, 'seeds')} of {2 * int(claim.get('seeds') or 0)} censored)"
        robust = claim.get("robust")
        decided = verdict in ("reproduced", "not reproduced")
        mark = " (every reading agrees)" if decided and (robust is True or robust == "True") else ""
        if said == NOMINAL_ONLY:
            q = claim.get("q_value") if verdict == "reproduced" else claim.get("q_against")
            mark = (f"<br><small>nominal: {html.escape(verdict)} at its own 5% test; q {q:.3f} over the family"
                    f"</small>{mark}")
        out = claim.get("one_seed_out")
        if decided and isinstance(out, str) and out:
            mark += f"<br><small>any one seed out: {html.escape(seeds_out_words(out))}</small>"
        for study, row in (later or {}).get(claim["id"], []):
            mark += f"<br><small>re-tested in {_follow_up(study, row)}</small>"
        other = _other_readings(claim.get("other_readings"))
        why = claim.get("why")
        reading = html.escape(str(claim.get("reading") or claim.get("metric", "")))
        if isinstance(why, str) and why:
            reading = f"<span title='{html.escape(why)}'>{reading}</span>"
        rows.append(
            f"<tr><td>{html.escape(str(claim['text']))}{_break_even(claim)}</td><td>{link}</td>"
            f"<td class='n'>{paper}</td><td>{reading}</td><td class='n'>{html.escape(_measured(claim))}</td>"
            f"<td class='n'>{_p(claim)}</td><td class='n'>{seeds}</td>"
            f"<td><span class='badge' style='background:{colour}'>{html.escape(shown)}</span>{mark}</td>"
            f"<td>{other}</td><td>{html.escape(_decided_by(claim))}</td></tr>")
    return f"<table><thead>{head}</thead><tbody>{''.join(rows)}</tbody></table>"


def _counts(part: pd.DataFrame) -> tuple[int, int, int]:
    """Reproduced, not reproduced and undecided under the false-discovery rule (early-phase and nominal-only rows
    are neither)."""
    got = headlines(part).value_counts()
    return int(got.get("reproduced", 0)), int(got.get("not reproduced", 0)), int(got.get(LACK, 0))


def _robust(part: pd.DataFrame) -> int:
    decided = part[part["verdict"].isin(["reproduced", "not reproduced"])]
    return int(decided["robust"].astype(str).eq("True").sum()) if "robust" in decided else 0


def _holds(part: pd.DataFrame) -> int:
    return int(part["one_seed_out"].astype(str).eq("holds").sum()) if "one_seed_out" in part else 0


def _listing(part: pd.DataFrame) -> str:
    return "; ".join(html.escape(str(t)) for t in part["text"])


def budget_words(task: str, per_seed: pd.DataFrame | None) -> str:
    """Episodes and env steps per seed of a task's runs, and as a fraction of the paper's episodes where known."""
    if per_seed is None or "episodes" not in per_seed:
        return ""
    part = per_seed[per_seed["task"] == task]
    if part.empty:
        return ""
    low, high = int(part["episodes"].min()), int(part["episodes"].max())
    steps = int(part["steps"].max()) if "steps" in part else None
    span = f"{low:,}" if low == high else f"{low:,}–{high:,}"
    words = f"{span} episodes per seed" + (f" ({steps:,} env steps)" if steps else "")
    try:
        paper = get_card(task).paper_episodes
    except ValueError:
        paper = None
    if paper:
        share = (f"{100 * low / paper:.0f}%" if low == high else
                 f"{100 * low / paper:.0f}–{100 * high / paper:.0f}%")
        words += f", {share} of the paper's {paper:,} episodes"
    else:
        words += "; the paper does not say how many episodes it ran"
    return words


def summary_words(claims: pd.DataFrame, per_seed: pd.DataFrame | None = None, later: Later | None = None,
                  extensions: str = EXTENSIONS, preregistration: dict | None = None) -> str:
    """The answer in words: what kind of study this is (`answer.study_kind`), one sentence per task (what holds under
    the false-discovery rule, what does not, what is undecided and what would decide it; what later studies found
    of its claims, `later`), then the counts under the rule beside the nominal ones. A study that checks none of
    the paper's claims (the query-rule zoo: only rows marked extension, which test `extensions`) is summed up by its
    own claims: which hold, which do not (what its extension rows test, `extensions`, is said only where the study
    gives its own words for it); a confirmation (`preregistration`) first says what it fixed in advance."""
    ran = claims[claims["verdict"] != "not run in this profile"]
    paper = ran[ran["source"] != "extension"]
    own = paper.empty and not ran.empty
    judged = ran if own else paper
    tasks = list(dict.fromkeys(ran["task"]))
    lines = [answer.preregistered(preregistration) if preregistration else answer.study_kind(ran, tasks, own)]
    tested = html.escape(extensions, quote=False)
    if own:
        marked = f" (marked <i>extension</i>: {tested})" if extensions != EXTENSIONS else ""
        lines.append(f"<p>It checks none of the paper's claims: its {len(ran)} claim{'s' * (len(ran) != 1)} are its "
                     f"own{marked}; <i>holds</i> means it holds in this study.</p>")
    items = [answer.task_sentence(task, judged[judged["task"] == task], budget_words(task, per_seed)
                                  or "budget unknown", own, follow_up_words(claims, later or {}, task))
             for task in tasks if (judged["task"] == task).any()]
    lines.append(f"<ul class='answer'>{''.join(items)}</ul>")
    lines.append(answer.counts_sentence(judged, own, int((~ran["verdict"].isin([EARLY])).sum())))
    p_yes, p_no, _ = _counts(judged)
    decided = judged[headlines(judged).isin(["reproduced", "not reproduced"])]
    if len(decided):
        thin = (f" (a verdict from {MIN_SEEDS} seeds per method rests on every seed and cannot be tested so)"
                if "seeds" in decided and decided["seeds"].eq(MIN_SEEDS).any() else "")
        lines.append(f"<p>Of the {p_yes + p_no} counted: <i>robust</i> (every reading of the claim gives the same "
                     f"verdict) <b>{_robust(decided)}</b>; surviving any one seed of either method left out "
                     f"<b>{_holds(decided)}</b>{thin}.</p>")
    if len(ran) > len(paper) and not own:
        e_yes, e_no, e_open = _counts(ran[ran["source"] == "extension"])
        lines.append(f"<p>Beyond the paper ({len(ran) - len(paper)} rows marked <i>extension</i>: "
                     f"{tested}): {e_yes} hold, {e_no} do not, {e_open} undecided.</p>")
    not_run = len(claims) - len(ran)
    tail = f"<p>{not_run} claims concern tasks or methods this study did not run.</p>" if not_run else ""
    return "".join(lines) + tail


def _paired(claims: pd.DataFrame) -> pd.Series:
    """Which claims were judged paired by seed (claims.csv's `paired` column)."""
    if "paired" not in claims:
        return pd.Series(False, index=claims.index)
    return claims["paired"].fillna(False).astype(bool)


def _seed_counts(claims: pd.DataFrame) -> str:
    """', on N seeds per method (M on <task>)': each task's seed count (the most any of its claims was judged on),
    the count most tasks share first."""
    if "seeds" not in claims or claims.empty:
        return ""
    per_task = claims.groupby("task", sort=False)["seeds"].max().astype(int)
    common = int(per_task.mode().min())
    rest = ", ".join(f"{n} on {html.escape(TASKS.get(t, t))}" for t, n in per_task[per_task != common].items())
    return f", on {common} seeds per method{f' ({rest})' if rest else ''}"


def caveats(claims: pd.DataFrame, per_seed: pd.DataFrame | None = None) -> str:
    """The caveats a reader needs before trusting a verdict, as one short list; a line that does not apply to this
    study is left out."""
    seeds = _seed_counts(claims)
    items = ["<b>Seeds.</b> Verdicts come from exact permutation tests over seeds (Gehan's test where seeds are "
             "censored; equivalence tests for 'about' and 'close' claims), each at the 5% level" + seeds + "."]
    if "seeds" in claims and claims["seeds"].eq(MIN_SEEDS).any():
        items[0] += (f" With {MIN_SEEDS} seeds per method a comparison is 'reproduced' only if every seed of one "
                     "method lies beyond every seed of the other, and a median needs 4 seeds at all.")
    if _paired(claims).any():
        items.append("<b>Paired by seed.</b> Every method runs seed s from the same initial weights on the same "
                     "reset seeds, so a claim read 'paired by seed' compares the two methods seed by seed: an exact "
                     "sign-flip test of the mean per-seed difference and the 95% t interval of the differences, on the "
                     "seeds both ran; it is decided only where the two agree, and a censored seed leaves it undecided.")
    family = claims[~claims["verdict"].isin([EARLY, "not run in this profile"])]
    if len(family) == 1:
        items.append("<b>One claim.</b> It is the only one judged here: no multiplicity to correct.")
    elif len(family):
        nominal = headlines(family) == NOMINAL_ONLY
        items.append(f"<b>Many claims.</b> The {len(family)} claims judged here are one family: a verdict counts in "
                     "the summary only if its Benjamini-Hochberg q over the family is at most 0.05 (q beside p in the "
                     f"table); {int(nominal.sum())} pass{'es' * (int(nominal.sum()) == 1)} its own 5% test but not "
                     f"this rule and read{'s' * (int(nominal.sum()) == 1)} <i>nominal only</i>.")
    items.append("<b>Readings.</b> Each claim is judged under every reasonable reading (final score: training "
                 f"curve, last evaluation, mean of the {EVALS_WORDS}; convergence: first crossing, staying above, "
                 "the first crossing in env steps, or the first evaluation above the threshold (the agent alone, "
                 "without the expert's help); success: median, mean). The table's verdict is the primary reading's "
                 "(hover for why); a verdict is robust only where all agree. Each decided verdict is judged again "
                 "with any one seed of either method left out ('any one seed out': holds, or the seeds it rests on).")
    short = _short_tasks(claims, per_seed)
    if short:
        items.append(f"<b>Budgets.</b> The runs are shorter than the paper's on {html.escape(', '.join(short))} (see "
                     "each task's episodes below); claims about late episodes wait on longer runs.")
    items.append("<b>—</b> in a table: the value does not apply (TD3 asks for nothing) or could not be measured.")
    return "<ul id='caveats'>" + "".join(f"<li>{i}</li>" for i in items) + "</ul>"


def _short_tasks(claims: pd.DataFrame, per_seed: pd.DataFrame | None) -> list[str]:
    """The tasks this study ran whose runs are shorter than the paper's (its card's `budgets.paper` env steps; a task
    without one is not the paper's and is never called short)."""
    if per_seed is None or "steps" not in per_seed:
        return []
    short = []
    for task in [t for t in dict.fromkeys(claims["task"]) if t in set(per_seed["task"])]:
        steps = per_seed.loc[per_seed["task"] == task, "steps"]
        try:
            paper = get_card(task).budgets.get("paper")
        except ValueError:
            continue
        if len(steps) and paper and steps.max() < 0.95 * paper:
            short.append(TASKS.get(task, task))
    return short


def task_caption(caption: str, task: str, kind: str) -> str:
    """A caption citing this task's figure of the paper instead of all four tasks' ('paper Fig. 4, 8, 12, 16')."""
    caption = re.sub(r"\s*\(paper Fig\.[^)]*\)", "", caption)
    numbers = PAPER_FIGURES.get(task)
    if numbers and kind in ("reward", "success", "suggestions"):
        caption = caption.rstrip(".") + f" (paper Fig. {numbers[('reward', 'success', 'suggestions').index(kind)]})."
    return caption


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
    nothing watches nothing), 'not recorded' where an advised method's runs predate the context-switch count; gains
    per advice with two significant digits (not '-0.00')."""
    frame = frame.copy()
    silent = frame["advice_total"].fillna(0).eq(0) if "advice_total" in frame else pd.Series(False, frame.index)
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
    return table(frame, [c for c in HUMAN_COST if c in frame.columns], HUMAN_COST)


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
        said.append("this report was <b>built from a modified tree</b> (uncommitted changes: its tables may not "
                    "match any commit)")
    if dirty:
        said.append(f"cells trained from a modified tree (code that differed from its recorded commit, so the commit "
                    f"alone may not reproduce them; the paths changed are named): {html.escape(', '.join(dirty))}")
    return f"<p style='background:#f6d5d5;padding:6px'>Warning: {'; '.join(said)}.</p>" if said else ""


def _figure(path: Path, caption: str, anchor: str = "", wide: bool = False) -> str:
    """A figure inlined, half the page wide (two a row) or, `wide`, the whole width."""
    data = base64.b64encode(Path(path).read_bytes()).decode()
    ident = (f" id='{anchor}'" if anchor else "") + (" class='wide'" if wide else "")
    return (f'<figure{ident}><img alt="{html.escape(Path(path).name)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def _mean_interval(values, digits: int, signed: bool = False) -> str:
    """'mean [low, high]' of a 95% t interval over seeds (with a sign where `signed`, none on a value that rounds to
    zero: "0.000", not "-0.000"); the mean alone where the interval has no width at the digits shown (one value, no
    spread)."""
    values = pd.Series(values, dtype=float).dropna()
    if values.empty:
        return "—"
    mean, low, high = t_interval(values.to_numpy(), level=0.95)

    def shown(value: float) -> str:
        text = f"{value:z,.{digits}f}"
        return f"+{text}" if signed and not text.startswith("-") and float(text.replace(",", "")) != 0 else text

    return shown(mean) if shown(low) == shown(high) else f"{shown(mean)} [{shown(low)}, {shown(high)}]"


FRONTIER_HEADERS = {"method": "Method", "seeds": "Seeds", "advice": "Advice per seed [95%]",
                    "switches": "Context switches per seed",
                    "flown": f"Advised, {TAIL_WORDS} of training (seeds' range)",
                    "score": "Final score [95%]", "paired": "Final score − TD3's, paired by seed [95%]",
                    "alone": f"The agent alone ({EVALS_WORDS} evaluations) − TD3's, paired by seed [95%]"}
"""The frontier-in-numbers table's columns (`frontier_frame`) and their headers."""


def frontier_frame(per_seed: pd.DataFrame | None, task: str) -> pd.DataFrame:
    """The frontier figure in numbers, one row per method (cells as text): advice spent, context switches, the
    advised share of the steps the training reading averages (the expert's part of it), the final score (training-
    curve reading) with 95% t intervals over seeds, and the difference from TD3's of that score and of the agent
    alone's (its last 3 evaluations), paired by seed (every method runs seed s from TD3's initial weights and reset
    seeds: the seed sets much of a score, so the paired interval is the one that can tell methods apart). Empty
    without the columns or the task."""
    if per_seed is None or not {"advice_total", "final_score_train"} <= set(per_seed):
        return pd.DataFrame(columns=list(FRONTIER_HEADERS))
    part = per_seed[per_seed["task"] == task]
    rows = []
    def gap(method: str, column: str) -> str:
        if method == "td3" or column not in part:
            return "—"
        ours, td3 = paired_values(part, method, "td3", column)
        return _mean_interval(ours - td3, 3, signed=True) if ours.size else "—"

    for method, runs in part.groupby("method", sort=False):
        switches = runs["switches_total"].mean() if "switches_total" in runs else float("nan")
        flown = runs["final_advice_share"].dropna() if "final_advice_share" in runs else pd.Series(dtype=float)
        shares = sorted({f"{v:.0%}" for v in (flown.min(), flown.max())}, key=lambda s: float(s[:-1]))
        rows.append({"method": method, "seeds": len(runs), "advice": _mean_interval(runs["advice_total"], 0),
                     "switches": "—" if pd.isna(switches) else f"{switches:,.0f}",
                     "flown": "–".join(shares) if len(flown) else "—",
                     "score": _mean_interval(runs["final_score_train"], 3), "paired": gap(method, "final_score_train"),
                     "alone": gap(method, "final_score_last3")})
    return pd.DataFrame(rows, columns=list(FRONTIER_HEADERS))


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


AGGREGATED = ("Final expert-normalised scores (each seed's last evaluation) over the seeds that ran on every task "
              "(rliable)")


def aggregates_words(aggregates: pd.DataFrame, tasks: list[str]) -> str:
    """What the cross-task aggregates cover, naming any task left out because its expert does not beat the random
    policy (its `tasks` column: the tasks aggregated, space-separated; absent in tables of older runs)."""
    if "tasks" not in aggregates.columns:
        return f"<p>{AGGREGATED}.</p>"
    if aggregates.empty:
        return ("<p><b>No cross-task aggregate</b>: no task has both an expert that beats the random policy (see "
                "Experts) and seeds that ran on every such task.</p>")
    covered = str(aggregates["tasks"].iloc[0]).split()
    left = [html.escape(TASKS.get(t, t)) for t in tasks if t not in covered]
    words = f"<p>{AGGREGATED}"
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
                  answer.glossary(_methods(config, tables.get("per_seed")), config.get("variants") or {}, tasks)]
    if claims is not None:
        ran = claims["verdict"] != "not run in this profile"
        sign_flip = " (for a claim paired by seed, the sign-flip test's)" if _paired(claims[ran]).any() else ""
        extensions = config.get("extensions") or EXTENSIONS
        setup = answer.setup_items(cells, experts, claims[ran])
        parts += ["<h2>Summary</h2>", summary_words(claims, tables.get("per_seed"), later, extensions,
                                                    config.get("preregistration")),
                  ("<p><b>Setup</b></p><ul id='setup'>" + "".join(f"<li>{i}</li>" for i in setup) + "</ul>"
                   if setup else ""),
                  answer.glossary(_methods(config, tables.get("per_seed")), config.get("variants") or {}, tasks),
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
                    figure_anchor(task, kind), wide=kind in WIDE_FIGURES)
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
    files.write_text(Path(out), "\n".join(parts))
