"""The report's first section in plain words: what kind of study it is, one sentence per task (what holds under the
false-discovery rule, what does not, what is undecided and what would decide it), the setup a reader must know
before trusting a verdict, and a glossary of every method, rule and term the page uses.

Frames in (claims.csv, per_seed.csv), HTML strings out; report.py places them.
"""

from __future__ import annotations

import html
import re

import pandas as pd

from qdp.provenance import cpu_label
from qdp.study.claims import EARLY, EARLY_SHARE, LACK, NOMINAL_ONLY
from qdp.study.runs import METHOD_LABELS
from qdp.tasks import get_card

TASK_NAMES = {"pendulum": "Pendulum", "lunarlander": "LunarLander (continuous)",
              "bipedal_hardcore": "BipedalWalker hardcore", "walker2d": "Walker2d"}
NOT_RUN = "not run in this profile"


def task_name(task: str) -> str:
    return TASK_NAMES.get(task, task)


def headlines(claims: pd.DataFrame) -> pd.Series:
    """Each claim's verdict under the study's false-discovery rule (claims.csv `headline`; a table written before
    it existed: its per-test verdict)."""
    return claims["headline"] if "headline" in claims else claims["verdict"]


def _short(text: str, task: str) -> str:
    """A claim's words without the task they name (the sentence already says it): 'QDP-HRL converges faster than
    TD3 (LunarLander)' -> 'QDP-HRL converges faster than TD3'; '(final score; Walker2d)' -> '(final score)'."""
    names = "|".join(re.escape(n) for n in {task_name(task), task_name(task).split(" (")[0], task})
    text = re.sub(rf"\s*\((?:{names})\)$", "", str(text))
    return re.sub(rf";\s*(?:{names})\)$", ")", text)


def _listed(part: pd.DataFrame, task: str) -> str:
    return "; ".join(html.escape(_short(t, task)) for t in part["text"])


def early_tasks(claims: pd.DataFrame) -> list[str]:
    """The tasks whose runs are an early phase (some claim there reads EARLY), in table order."""
    return list(dict.fromkeys(claims.loc[claims["verdict"] == EARLY, "task"]))


def study_kind(claims: pd.DataFrame, tasks: list[str], own: bool = False) -> str:
    """The first sentence: what this page is (a replication, an early-phase run on some or every task; `own`: a
    study of its own claims, not the paper's)."""
    early = early_tasks(claims)
    share = f"at most {EARLY_SHARE:.0%} of the paper's length in env steps"
    if own:
        words = ("This study tests claims of its own beyond the paper (its question is the title)." +
                 (f" On <b>{html.escape(', '.join(task_name(t) for t in early))}</b> its runs are an <b>early "
                  f"phase</b> ({share}): claims there about the end of training are measured, not judged."
                  if early else ""))
        return f"<p class='summary'>{words}</p>"
    if early and set(tasks) <= set(early):
        return (f"<p class='summary'><b>This is an early-phase run, not a replication</b>: on every task the runs "
                f"are {share}. It shows how the methods start; its claims about the end of training (final scores, "
                f"convergence) are measured and shown, never called reproduced or not.</p>")
    if early:
        names = ", ".join(task_name(t) for t in early)
        return (f"<p class='summary'>This study re-runs the paper's experiments. On <b>{html.escape(names)}</b> its "
                f"runs are an <b>early phase</b> ({share}): claims there about the end of training (final scores, "
                f"convergence) are measured, not judged.</p>")
    return "<p class='summary'>This study re-runs the paper's experiments at (or near) the paper's length.</p>"


def preregistered(pre: dict) -> str:
    """A confirmation's first paragraph: what was fixed in advance, when and at which commit, and the claim it
    re-tests (linked to that study's report)."""
    study, _, claim = str(pre["confirms"]).partition("/")
    link = f"<a href='../{html.escape(study)}/index.html#claims'>{html.escape(study)}'s claim {html.escape(claim)}</a>"
    return (f"<p class='summary'><b>A pre-registered confirmation</b> of {link}, on seeds no other study used and "
            f"judged on them alone. Fixed {html.escape(str(pre['fixed']))}, at commit "
            f"<code>{html.escape(str(pre['commit']))}</code>: the hypothesis ({html.escape(str(pre['hypothesis']))}), "
            f"the test ({html.escape(str(pre['test']))}) and the seeds ({html.escape(str(pre['seeds']))}).</p>")


def _remedies(part: pd.DataFrame) -> str:
    """What the undecided claims wait on, counted: 'a longer budget (2), more seeds (3)'."""
    wants = part["decided_by"].astype(str) if "decided_by" in part else pd.Series("", index=part.index)
    groups = {"a longer budget": wants.eq("a longer budget"),
              "more seeds than this study has": wants.str.startswith("~") | wants.str.startswith("≥"),
              "nothing affordable (no difference to find)": wants.str.startswith(">"),
              "nothing: undecidable at the paper's own budget": wants.eq("undecidable at the paper's budget")}
    said = [f"{name} ({int(mask.sum())})" for name, mask in groups.items() if mask.any()]
    return ", ".join(said)


def task_sentence(task: str, part: pd.DataFrame, budget: str, own: bool, extra: str = "") -> str:
    """One task's answer: what holds under the false-discovery rule, what does not, what holds only at its own 5%
    test, what is undecided and what would decide it, what an early phase measured without judging (then `extra`,
    HTML)."""
    head = headlines(part)
    yes, no = ("holds", "does not hold") if own else ("reproduced", "not reproduced")
    said = []
    if (head == "reproduced").any():
        said.append(f"<b>{yes}</b>: {_listed(part[head == 'reproduced'], task)}")
    if (head == "not reproduced").any():
        said.append(f"<b>{no}</b>: {_listed(part[head == 'not reproduced'], task)}")
    nominal = part[head == NOMINAL_ONLY]
    for side, words in (("reproduced", yes), ("not reproduced", no)):
        these = nominal[nominal["verdict"] == side]
        if len(these):
            said.append(f"{words} at {'its' if len(these) == 1 else 'their'} own 5% test only, not under the "
                        f"false-discovery rule: {_listed(these, task)}")
    if not said:
        said.append(f"nothing is {yes} or {no} yet")
    open_ = part[head == LACK]
    if len(open_):
        said.append(f"{len(open_)} undecided, waiting on {_remedies(open_)}")
    early = part[head == EARLY]
    if len(early):
        said.append(f"{len(early)} claim{'s' * (len(early) != 1)} about the end of training measured, not judged "
                    "(early phase)")
    return f"<li><b>{html.escape(task_name(task))}</b> ({html.escape(budget)}): {'; '.join(said)}.{extra}</li>"


def counts_sentence(judged: pd.DataFrame, own: bool, family: int, with_checks: bool = False) -> str:
    """The headline counts of `judged` (the paper's claims, or a study's own) under the false-discovery rule over
    the study's `family` (every claim it judged, extension rows and design checks, `with_checks`, included),
    beside the per-test (nominal) ones."""
    head, nominal = headlines(judged), judged["verdict"]
    counted = int((~nominal.isin([EARLY, NOT_RUN])).sum())
    yes, no = ("hold", "do not hold") if own else ("reproduced", "not reproduced")
    early = int((nominal == EARLY).sum())
    early_words = f"; {early} about the end of training sit in an early phase and are not judged" if early else ""
    rows = "its design checks" if own else "its extension rows" + (" and design checks" if with_checks else "")
    over = "these" if family == counted else f"all {family} claims the study judged, {rows} too"
    rule = (f"under the false-discovery rule (Benjamini-Hochberg q ≤ 0.05 over {over})" if family > 1 else
            "(one claim: no multiplicity to correct)")
    nominal_words = (f"; at each claim's own 5% test (<i>nominal</i>) {int((nominal == 'reproduced').sum())} and "
                     f"{int((nominal == 'not reproduced').sum())}" if family > 1 else "")
    decided = int((head == "reproduced").sum()), int((head == "not reproduced").sum())
    rest = f", {counted - sum(decided)} undecided" if counted > sum(decided) else ""  # the counts add up to the total
    return (f"<p>Of the <b>{counted}</b> claim{'s' * (counted != 1)} judged here, "
            f"<b>{decided[0]}</b> {yes} and <b>{decided[1]}</b> {no} {rule}{rest}{nominal_words}{early_words}.</p>")


# ---- the setup a reader must know ----------------------------------------------------------------------------------

def cell_record(record: dict) -> dict[str, str]:
    """What a cell's config.json says of how it was trained (old records lack some fields: 'not recorded')."""
    config, effective = record.get("config", {}), record.get("effective") or {}
    git = str(record.get("git", "not recorded"))
    return {"commit": git[:12] + ("-dirty" if git.endswith("-dirty") else ""),
            "cpu": cpu_label(record.get("versions", {})),
            # what the run computed with (`effective`: a bf16 request on a CPU without it runs float32), else its config
            "dtype": str(effective.get("td3.hidden_dtype", config.get("td3", {}).get("hidden_dtype", "float32"))),
            "compile": str(effective.get("td3.compile", config.get("td3", {}).get("compile", False))),
            "steps": f"{config.get('total_steps', 0):,}"}


def setup_items(cells: dict[str, dict[str, list[dict]]], experts: dict[str, dict], claims: pd.DataFrame) -> list[str]:
    """Setup facts that qualify the verdicts, each one line: the numeric path of each task's cells (what they
    computed with), the commits they were trained at, experts below their target, PHRL's probability."""
    items = []
    paths, commits = [], set()
    for task, methods in cells.items():
        described = [cell_record(r) for records in methods.values() for r in records]
        if not described:
            continue
        kinds = sorted({f"{d['dtype']} {'compiled' if d['compile'] == 'True' else 'eager'}" for d in described})
        paths.append(f"{task_name(task)}: {' and '.join(kinds)}")
        commits |= {d["commit"] for d in described}
    if paths:
        items.append("<b>Numeric path</b> (what each task's cells computed with, from their records): "
                     + html.escape("; ".join(paths)) + ".")
    if commits:
        items.append(f"<b>Code</b>: the cells were trained at {len(commits)} commit{'s' * (len(commits) > 1)} "
                     f"({html.escape(', '.join(sorted(commits)))}; the Provenance table says which).")
    weak = []
    for task, record in experts.items():
        for name in ("expert", "subexpert"):
            r = record.get(name, {})
            if r.get("target_reached") is False:
                weak.append(f"{task_name(task)} {name} {r.get('eval_mean', float('nan')):.0f} of its target "
                            f"{r.get('target', float('nan')):.0f}")
    if weak:
        items.append("<b>Experts below their target</b> (the best checkpoint was kept; scores are normalised by "
                     "it): " + html.escape("; ".join(weak)) + ".")
    breaks = claims.dropna(subset=["break_even_p"]) if "break_even_p" in claims else claims.iloc[:0]
    if len(breaks):
        values = ", ".join(f"{task_name(t)} {p:.3f}" for t, p in zip(breaks["task"], breaks["break_even_p"]))
        items.append("<b>PHRL's probability</b>: the paper does not give it; PHRL here asks with p = 0.2. "
                     "'Fewer suggestions than PHRL' holds for any p above its break-even value (where PHRL would "
                     f"spend what QDP-HRL spent): {html.escape(values)}.")
    return items


# ---- the glossary --------------------------------------------------------------------------------------------------

METHOD_WORDS = {
    "td3": "TD3 (Fujimoto et al., 2018) without advice: the learner every advised method builds on.",
    "qdp-hrl": "the paper's method: TD3 that asks the expert for the action when its twin critics disagree more "
               "than at any step of a sliding window of recent steps, only while the return gate is open; advised "
               "actions are executed and kept in a second buffer that adds an advantage loss to the critic.",
    "phrl": "the paper's baseline: the same advice path, asking at random (each step with probability p while the "
            "return gate is open) and without the advantage loss.",
    "qdp-subhrl": "QDP-HRL advised by a sub-optimal expert (a policy stopped at about half the expert's level).",
    "phrl-matched": "PHRL whose advice is capped at what QDP-HRL spent on the same task and seed: the two compared "
                    "at equal advice (an addition of this harness).",
}
ADVISOR_NAMES = {"expert": "expert", "subexpert": "sub-optimal expert", "human": "person", "replay": "recorded person",
                 "clone": "clone of a person"}
RULE_WORDS = {
    "never": "never asks (TD3)", "bernoulli": "asks at random, each step with a fixed probability",
    "qdp": "asks where the twin critics disagree more than anywhere in the recent window (the paper's rule)",
    "always": "asks at every step while the return gate is open",
    "novelty": "asks where |Q1 − Q2| is in the top share (target rate) of the recent window",
    "risk": "asks where min(Q1, Q2) of the agent's own action is in the bottom share of the recent window",
    "hysteresis": "starts asking on novelty's threshold and stops only below a lower one",
}
TERMS = {
    "return gate": "advice is asked for only while the agent's moving-average episode return is below the task's "
                   "gate (paper eq. 8); above it no one needs to watch.",
    "success threshold": "an episode whose raw return is above it is a success; a method converges when the "
                         "moving average of its training returns, over full windows, first passes it.",
    "censored": "a seed that had not converged (or was still advised) when its budget ended: its value is known only "
                "to lie beyond its budget; comparisons are made over the horizon every seed of both methods was "
                "watched.",
    "expert-normalised score": "(return − random policy's) / (expert's − random policy's): 0 is random, 1 the "
                               "shipped expert.",
    "nominal": "a verdict of a claim's own one-sided test at the 5% level (exact permutation or Gehan tests over "
               "seeds; equivalence tests for 'about' and 'close' claims).",
    "false-discovery rule": "a claim counts as reproduced (or not) in the headline only if its Benjamini-Hochberg q "
                            "over all claims judged in the study is at most 0.05.",
    "early phase": f"runs of at most {EARLY_SHARE:.0%} of the paper's length: claims about the end of training are "
                   "measured there, not judged.",
    "design check": "a claim the study's comparisons rest on, not a finding (a budget-matched variant spends its "
                    "target's advice): said apart from the counts, judged at its own 5% test, kept in the family.",
    "robust": "every reading of a claim (other final-score, convergence or success measures) gives the same "
              "verdict.",
}


def variant_words(name: str, variant: dict, tasks: list[str]) -> str:
    """A study variant in words, from its definition (config `variants`): its base method, rule, probability,
    advice cap and the method whose advice it matches."""
    base = METHOD_LABELS.get(variant.get("method", ""), variant.get("method", ""))
    settings = dict(variant.get("set") or {})
    said = [f"{base}'s advice path"]
    rule = settings.get("advice.query_rule")
    if rule:
        said.append(RULE_WORDS.get(rule, f"rule {rule}"))
    if "advice.bernoulli_p" in settings:
        said.append(f"p = {settings['advice.bernoulli_p']}")
    caps = [(task, s["advice.advice_cap"]) for task, s in (variant.get("task_set") or {}).items()
            if "advice.advice_cap" in s]
    if "advice.advice_cap" in settings:
        caps = [(t, settings["advice.advice_cap"]) for t in tasks]
    if caps:
        said.append("advice capped at " + ", ".join(f"{c:,} steps a seed on {task_name(t)}" for t, c in caps))
    if variant.get("match_advice"):
        matched = METHOD_LABELS.get(variant["match_advice"], variant["match_advice"])
        said.append(f"its probability set per task and seed so that it spends what {matched} spent (equal advice)")
    own = [f"{key}={value}" for key, value in settings.items() if key.startswith("plugin.")]
    if own:
        said.append("with " + ", ".join(own))
    return "; ".join(said) + "."


def method_words(method: str) -> str:
    """A method in words: the paper's in METHOD_WORDS; another registered one (a plugin's) from its delta: its rule
    (the rule's own first sentence), its advisor and whether it has the advantage loss."""
    if method in METHOD_WORDS:
        return METHOD_WORDS[method]
    from qdp import plugins

    delta = plugins.methods().get(method)
    if delta is None:
        return "a method of this study."
    name, advisor = delta.get("advice.query_rule", "never"), delta.get("advice.advisor", "expert")
    if name == "never":
        return "TD3 without advice, under another name."
    try:
        rule = RULE_WORDS.get(name) or plugins.first_sentence(plugins.get("rule", name).load().__doc__, limit=240)
    except ValueError:
        rule = f"rule {name}"
    loss = "with" if delta.get("advice.advantage_loss") else "without"
    origin = plugins.get("method", method).origin
    source = "" if origin == "qdp" else f" (registered by {origin.split('(')[-1].rstrip(')')})"
    return (f"TD3 that asks the {ADVISOR_NAMES.get(advisor, advisor)} by the rule '{name}': {rule}; "
            f"{loss} the advantage loss{source}.")


TERM_STEMS = {"expert-normalised score": "expert-normalised", "false-discovery rule": "false-discovery",
              "design check": "design check", "nominal": "nominal", "robust": "robust"}
"""What a page must say for a term to be defined on it (the term itself where not listed)."""
ALWAYS = ("return gate", "success threshold")
"""Terms every page defines: they say what its numbers are measured against, task by task."""


def glossary(methods: list[str], variants: dict[str, dict], tasks: list[str], page: str | None = None) -> str:
    """Every method of the study (its display name), the task's thresholds (`ALWAYS`) and every other term the
    page uses (`page`: its HTML without the glossary; None: every term), as a definition list."""
    said = None if page is None else html.unescape(re.sub(r"<[^>]+>", " ", page)).lower()
    rows = []
    for method in methods:
        words = variant_words(method, variants[method], tasks) if method in variants else method_words(method)
        rows.append((METHOD_LABELS.get(method, method), words))
    for term, words in TERMS.items():
        if said is not None and term not in ALWAYS and TERM_STEMS.get(term, term) not in said:
            continue
        if term in ("return gate", "success threshold"):
            values = []
            for task in tasks:
                try:
                    card = get_card(task)
                except ValueError:
                    continue
                value = card.return_gate if term == "return gate" else card.success_threshold
                values.append(f"{task_name(task)} {value:g}")
            words += f" Here: {', '.join(values)}." if values else ""
        rows.append((term, words))
    body = "".join(f"<dt>{html.escape(term)}</dt><dd>{html.escape(words)}</dd>" for term, words in rows)
    return f"<details open id='glossary'><summary>What the page's names mean</summary><dl>{body}</dl></details>"
