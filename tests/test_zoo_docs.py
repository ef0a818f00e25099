"""docs/zoo.md's Pendulum tables agree with the committed cells' own logs (advice, switches, training return, the
paired score gap to TD3), so a number quoted there recomputes from results/zoo/ (scripts/lab/interim_cells.py and
seed_pairing.py print them)."""

import importlib
import importlib.util
import re

import pytest

from qdp.files import ROOT

_spec = importlib.util.spec_from_file_location("interim_cells", ROOT / "scripts" / "lab" / "interim_cells.py")
interim_cells = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(interim_cells)


def _number(text: str) -> float:
    return float(text.strip().replace("−", "-"))


def _rows(heading: str) -> list[list[str]]:
    """The table rows of docs/zoo.md's first table after `heading` (a line prefix), header and rule left out."""
    text = (ROOT / "docs" / "zoo.md").read_text()
    start = text.index(heading)
    block = text[text.index("\n|", start):]
    lines = []
    for line in block.splitlines()[1:]:
        if not line.startswith("|"):
            break
        lines.append([c.strip() for c in line.strip().strip("|").split("|")])
    return lines[2:]


def _method(cell: str) -> str:
    return re.search(r"`([^`]+)`", cell).group(1)


def _span(cell: str) -> tuple[float, float]:
    parts = cell.split("–") if "–" in cell and "…" not in cell else cell.split("…")
    return (_number(parts[0]), _number(parts[-1]))


@pytest.fixture(scope="module")
def cells():
    logs = interim_cells.committed_logs("zoo", "pendulum")
    if not logs:
        pytest.skip("no zoo Pendulum cells are committed")
    return interim_cells.per_seed(logs, window=10).groupby("method")


def _check(method, advice, switches, cells):
    run = cells.get_group(method)
    assert _span(advice) == (run["advice"].min(), run["advice"].max()), f"{method}: advice {advice}"
    # medians of an even number of seeds end in .5: the docs round either way
    assert abs(_number(switches) - run["switches"].median()) <= 0.5, f"{method}: switches {switches}"


def test_the_cells_table_recomputes_from_the_logs(cells):
    rows = _rows("What is in (committed), per cell")
    assert len(rows) == len(cells), "docs/zoo.md's cells table leaves out or repeats a committed method"
    for cell, seeds, advice, switches, final in rows:
        method = _method(cell)
        run = cells.get_group(method)
        assert _span(seeds) == (run["seed"].min(), run["seed"].max()) and len(run) == 10, f"{method}: seeds"
        _check(method, advice, switches, cells)
        median, spread = re.fullmatch(r"(\S+) \((.+)\)", final).groups()
        assert _number(median) == round(run["final_return"].median()), f"{method}: median return {median}"
        assert _span(spread) == (round(run["final_return"].min()), round(run["final_return"].max())), method


def test_the_frontier_table_recomputes_from_the_logs(cells):
    rows = _rows("## Pendulum's frontier")
    assert len(rows) == len(cells) - 1  # every method but TD3, which the score column is measured against
    for _rule, cell, advice, switches, _score in rows:
        _check(_method(cell), advice, switches, cells)


def test_the_frontier_s_score_gaps_recompute_from_the_logs(cells, monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "scripts" / "lab"))
    seed_pairing = importlib.import_module("seed_pairing")
    _study, metrics = seed_pairing.committed_metrics("zoo", "pendulum")
    rows = _rows("## Pendulum's frontier")
    methods = [_method(cell) for _rule, cell, *_ in rows]
    table = seed_pairing.pairing_table(metrics, [(m, "td3") for m in methods],
                                       seed_pairing.READINGS["final_score"][0][1]).set_index("method")
    for method, (*_, score) in zip(methods, rows):
        mean, low, high = (_number(x) for x in re.fullmatch(r"(\S+) \[(\S+), (\S+)\]", score).groups())
        got = table.loc[method, ["difference", "paired_low", "paired_high"]].to_numpy()
        assert abs(got - [mean, low, high]).max() <= 0.0005 + 1e-9, f"{method}: docs {score}, logs {got.round(4)}"
