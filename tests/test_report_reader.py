"""A reader's test of the shipped reports (reports/<study>/index.html, as committed): the first section answers per
task in a sentence, every method the page shows is defined in its glossary, no claim about the end of training is
given a verdict at an early-phase budget, and no raw dict or JSON reaches the page. `reader_problems` is the check;
the tests run it on each shipped report and on a page built here at an early-phase budget."""

import html
import re
from pathlib import Path

import pandas as pd
import pytest

from qdp.study.answer import task_name
from qdp.study.claims import EARLY
from qdp.study.runs import METHOD_LABELS

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = ("replication", "zoo", "confirm", "confirm2")


def _text(fragment: str) -> str:
    return re.sub(r"\s+", " ", html.unescape(re.sub(r"<[^>]+>", " ", fragment))).strip()


def reader_problems(page: str, claims: pd.DataFrame, methods: list[str]) -> list[str]:
    """What a reader who never opened the docs would miss on `page` (HTML), given its claims table and the methods
    its per-seed table holds: one line per problem."""
    problems = []
    start = page.find("<h2>Summary</h2>")
    if start < 0:
        return ["no Summary section"]
    end = page.find("<h2", start + 4)
    first = page[start:end if end > 0 else len(page)]
    ran = claims[claims["verdict"] != "not run in this profile"]
    for task in dict.fromkeys(ran["task"]):
        if f"<li><b>{html.escape(task_name(task))}</b> (" not in first:
            problems.append(f"no sentence for {task_name(task)} in the first section")
    glossary = re.search(r"<details open id='glossary'>(.*?)</details>", first, re.S)
    terms = set(re.findall(r"<dt>(.*?)</dt>", glossary.group(1))) if glossary else set()
    for method in methods:
        if html.escape(METHOD_LABELS.get(method, method)) not in terms:
            problems.append(f"method {METHOD_LABELS.get(method, method)} is not in the glossary")
    for term in ("return gate", "success threshold"):
        if term not in terms:
            problems.append(f"'{term}' is not in the glossary")
    if "headline" in claims:
        early = claims[claims["verdict"] == EARLY]
        judged = early[early["headline"].isin(["reproduced", "not reproduced"])]
        problems += [f"an early-phase claim has a verdict: {text}" for text in judged["text"]]
    early_texts = set(claims.loc[claims["verdict"] == EARLY, "text"].astype(str))
    for item in re.findall(r"<li><b>.*?</li>", first, re.S):
        said = _text(item)
        for verdict in ("reproduced:", "not reproduced:"):
            listed = said.split(verdict, 1)[1].split(";")[0] if verdict in said else ""
            problems += [f"the summary calls the early-phase claim '{t}' {verdict[:-1]}" for t in early_texts
                         if t.split(" (")[0] in listed]
    body = page.split("<summary>Configuration", 1)[0]
    if re.search(r"\{'[a-z_]+': |\{\"[a-z_]+\": ", _text(body)):
        problems.append("a raw dict or JSON object on the page")
    return problems


@pytest.mark.parametrize("study", SHIPPED)
def test_a_reader_of_a_shipped_report_finds_the_answer_and_every_name_defined(study):
    folder = ROOT / "reports" / study
    page = (folder / "index.html").read_text(encoding="utf-8")
    claims = pd.read_csv(folder / "tables" / "claims.csv")
    methods = list(dict.fromkeys(pd.read_csv(folder / "tables" / "per_seed.csv")["method"]))
    assert reader_problems(page, claims, methods) == []


def test_the_reader_check_sees_a_missing_sentence_an_undefined_method_and_a_judged_early_claim(tmp_path):
    from test_claims import claim_of, metrics

    from qdp.study.claims import judge_all
    from qdp.study.report import build

    per_seed = metrics((40, 41, 42), (80, 81, 82))  # 30,000 env steps a seed: a quarter of 120,000
    claims = judge_all([claim_of("less", "convergence", text="QDP-HRL converges faster than TD3 (LunarLander)"),
                        claim_of("less", "advice_total", versus="phrl", id="adv",
                                 text="QDP-HRL needs fewer suggestions than PHRL (LunarLander)")],
                       per_seed, ["lunarlander"], 100, 0, paper_steps={"lunarlander": 400_000})
    assert list(claims["verdict"]) == [EARLY, "reproduced"]
    page = tmp_path / "index.html"
    build(page, "ci", ["lunarlander"], {}, {}, {"claims": claims, "per_seed": per_seed}, {},
          {"git": "x", "config": {"methods": ["td3", "qdp-hrl", "phrl"]}})
    text = page.read_text()
    assert reader_problems(text, claims, ["td3", "qdp-hrl", "phrl"]) == []
    assert "<b>This is an early-phase run, not a replication</b>" in text and "How do the methods start?" in text
    assert "1 claim about the end of training measured" in text
    assert "<b>reproduced</b>: QDP-HRL needs fewer suggestions than PHRL;" in text
    # the check itself: a method the glossary lacks, a task without its sentence, an early claim called reproduced
    assert reader_problems(text, claims, ["td3", "mine"]) == ["method mine is not in the glossary"]
    other = claims.assign(task="walker2d")
    assert "no sentence for Walker2d in the first section" in reader_problems(text, other, [])
    judged = claims.assign(headline=["reproduced", "reproduced"])
    assert reader_problems(text, judged, []) == [
        "an early-phase claim has a verdict: QDP-HRL converges faster than TD3 (LunarLander)"]
