"""The report's table of claims: each claim's figure, measured difference, verdict, other readings, what would
decide it, and the verdicts later studies (follow-ups) reached on it."""

from __future__ import annotations

import html
import math
import re

import pandas as pd

from qdp.study.claims import EARLY, LACK, NOMINAL_ONLY
from qdp.study.html_tables import INTEGER, PERCENT, number
from qdp.study.runs import METHOD_LABELS

PAPER_FIGURES = {"pendulum": (4, 5, 6), "lunarlander": (8, 9, 10), "bipedal_hardcore": (12, 13, 14),
                 "walker2d": (16, 17, 18)}
"""The paper's reward, success-rate and suggestion figure of each task."""


VERDICTS = {"reproduced": "#d7f0d7", "not reproduced": "#f6d5d5", "not enough budget/seeds to say": "#f3ecd0",
            "not run in this profile": "#eeeeee", NOMINAL_ONLY: "#e8efd9", EARLY: "#dde8f3"}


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
        if str(claim.get("check")) == "True":  # a bool, numpy's, or read back from claims.csv
            mark += "<br><small>design check (not a finding)</small>"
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
