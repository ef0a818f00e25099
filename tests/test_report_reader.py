"""A reader's test of the shipped reports (reports/<study>/index.html, as committed): the first section answers per
task in a sentence, every method the page shows is defined in its glossary, no claim about the end of training is
given a verdict at an early-phase budget, and no raw dict or JSON reaches the page. `reader_problems` is the check;
the tests run it on each shipped report and on a page built here at an early-phase budget. `shrunk_figures`: no
figure is shown smaller than it was drawn (its legends would be smaller than 9 points on the page)."""

import base64
import html
import re
import struct
from pathlib import Path

import pandas as pd
import pytest

from qdp.study.answer import task_name
from qdp.study.claims import EARLY
from qdp.study.layout import DPI
from qdp.study.report import PAGE_PX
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


def shrunk_figures(page: str) -> list[str]:
    """The figures of `page` shown smaller than they were drawn (their text smaller on the page than in the figure:
    a 6-inch figure at half the page put 9-point legends at ~5 points), one line each."""
    problems = []
    for ident, style, data in re.findall(r"<figure id='([^']*)'([^>]*)><img [^>]*src=\"data:image/png;base64,"
                                         r"([A-Za-z0-9+/=]{32})", page):
        drawn = struct.unpack(">I", base64.b64decode(data)[16:20])[0] / DPI * 96  # CSS px
        width = re.search(r"width:([\d.]+)%", style)
        if width is None:
            problems.append(f"{ident}: no width of its own (shown at the page's default, not its drawn size)")
        elif float(width.group(1)) / 100 * PAGE_PX < 0.98 * min(drawn, PAGE_PX):
            problems.append(f"{ident}: shown at {float(width.group(1)) / 100 * PAGE_PX:.0f} px, drawn {drawn:.0f}")
    return problems


@pytest.mark.parametrize("study", SHIPPED)
def test_a_shipped_report_shows_each_figure_at_the_size_it_was_drawn(study):
    page = (ROOT / "reports" / study / "index.html").read_text(encoding="utf-8")
    assert "<figure id=" in page
    assert shrunk_figures(page) == []


def test_the_figure_check_sees_a_figure_shown_smaller_than_drawn():
    from conftest import png_bytes

    def page(width: str, px: int) -> str:
        data = base64.b64encode(png_bytes(px)).decode()
        return f"<figure id='fig-a'{width}><img alt='a' src=\"data:image/png;base64,{data}\"><figcaption>"

    assert shrunk_figures(page(" style='width:47.0%'", 864)) == []  # 5.4 in drawn, 518 px shown
    assert shrunk_figures(page(" style='width:48.0%'", 1008)) == ["fig-a: shown at 529 px, drawn 605"]  # 6.3 in
    assert shrunk_figures(page(" class='wide'", 1008)) == [
        "fig-a: no width of its own (shown at the page's default, not its drawn size)"]
    assert shrunk_figures(page(" style='width:100.0%'", 4000)) == []  # wider than the page: the page's width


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


def test_the_glossary_defines_the_terms_its_page_uses_and_the_thresholds_always():
    from qdp.study.answer import glossary

    def terms(page):
        return re.findall(r"<dt>(.*?)</dt>", glossary(["td3"], {}, ["pendulum"], page))

    plain = terms("<p>Final scores of TD3, 5 seeds.</p>")
    assert plain == ["TD3", "return gate", "success threshold"]  # no early phase, no censoring, no design check
    used = terms("<p>3 seeds were <i>censored</i>; these claims lie in the <b>early phase</b>; scores are "
                 "expert-normalised</p>")
    assert {"censored", "early phase", "expert-normalised score"} <= set(used) and "design check" not in used
    assert "early phase" in terms(None) and "design check" in terms(None)  # no page: every term
