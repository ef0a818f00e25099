"""The report's words: the summary (what holds, under which rule, with which budget), the caveats, the captions of
the task sections and the cross-task aggregates in a sentence."""

from __future__ import annotations

import html
import re

import pandas as pd

from qdp.study import answer
from qdp.study.answer import TASK_NAMES, headlines
from qdp.study.claims import EARLY, EVALS_WORDS, LACK, MIN_SEEDS, NOMINAL_ONLY
from qdp.study.claims_table import PAPER_FIGURES, Later, follow_up_words
from qdp.study.design import StudyConfig
from qdp.tasks import get_card

TITLE, EXTENSIONS = StudyConfig.title, StudyConfig.extensions  # config/schema.yaml's defaults: the replication's


def _counts(part: pd.DataFrame) -> tuple[int, int, int]:
    """Reproduced, not reproduced and undecided under the false-discovery rule (early-phase and nominal-only rows
    are neither)."""
    got = headlines(part).value_counts()
    return int(got.get("reproduced", 0)), int(got.get("not reproduced", 0)), int(got.get(LACK, 0))


def design_checks(claims: pd.DataFrame) -> pd.Series:
    """Which claims check the study's design rather than state a finding (claims.csv `check`; e.g. a budget-matched
    variant spends its target's advice): counted apart (a table written before the column has none)."""
    if "check" not in claims:
        return pd.Series(False, index=claims.index)
    return claims["check"].fillna(False).astype(bool)


def checks_words(checks: pd.DataFrame) -> str:
    """The design checks in a sentence: how many hold at their own 5% test, and which do not or are undecided."""
    if checks.empty:
        return ""
    verdict = checks["verdict"]
    said = [f"<b>{int((verdict == 'reproduced').sum())} of {len(checks)}</b> hold at their own 5% test"]
    for side, words in (("not reproduced", "do not hold"), (LACK, "undecided"), (EARLY, "early phase")):
        if (verdict == side).any():
            said.append(f"{words}: {_listing(checks[verdict == side])}")
    return (f"<p>Design checks (what the comparisons rest on, e.g. that a budget-matched variant spends its "
            f"target's advice; not findings, so not counted above): {'; '.join(said)}.</p>")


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
    everything = claims[claims["verdict"] != "not run in this profile"]
    checks = everything[design_checks(everything)]
    ran = everything[~design_checks(everything)]  # the findings: the design checks are said apart
    paper = ran[ran["source"] != "extension"]
    own = paper.empty and not ran.empty
    judged = ran if own else paper
    tasks = list(dict.fromkeys(ran["task"]))
    lines = [answer.preregistered(preregistration) if preregistration else answer.study_kind(ran, tasks, own)]
    tested = html.escape(extensions, quote=False)
    if own:
        marked = f" (marked <i>extension</i>: {tested})" if extensions != EXTENSIONS else ""
        checked = f" and {len(checks)} design check{'s' * (len(checks) != 1)}" if len(checks) else ""
        lines.append(f"<p>It checks none of the paper's claims: its {len(ran)} claim{'s' * (len(ran) != 1)}"
                     f"{checked} are its own{marked}; <i>holds</i> means it holds in this study.</p>")
    items = [answer.task_sentence(task, judged[judged["task"] == task], budget_words(task, per_seed)
                                  or "budget unknown", own, follow_up_words(claims, later or {}, task))
             for task in tasks if (judged["task"] == task).any()]
    lines.append(f"<ul class='answer'>{''.join(items)}</ul>")
    lines.append(answer.counts_sentence(judged, own, int((~everything["verdict"].isin([EARLY])).sum()),
                                        with_checks=not checks.empty))
    lines.append(checks_words(checks))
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
    not_run = len(claims) - len(everything)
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
    rest = ", ".join(f"{n} on {html.escape(TASK_NAMES.get(t, t))}" for t, n in per_task[per_task != common].items())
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
            short.append(TASK_NAMES.get(task, task))
    return short


def task_caption(caption: str, task: str, kind: str) -> str:
    """A caption citing this task's figure of the paper instead of all four tasks' ('paper Fig. 4, 8, 12, 16')."""
    caption = re.sub(r"\s*\(paper Fig\.[^)]*\)", "", caption)
    numbers = PAPER_FIGURES.get(task)
    if numbers and kind in ("reward", "success", "suggestions"):
        caption = caption.rstrip(".") + f" (paper Fig. {numbers[('reward', 'success', 'suggestions').index(kind)]})."
    return caption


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
    left = [html.escape(TASK_NAMES.get(t, t)) for t in tasks if t not in covered]
    words = f"<p>{AGGREGATED}"
    if left:
        words += (f". <b>Left out: {', '.join(left)}</b>: the expert does not beat the random policy there (see "
                  "Experts), so no expert-normalised score is defined")
    return words + ".</p>"
