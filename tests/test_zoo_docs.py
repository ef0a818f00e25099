"""docs/zoo.md's tables of each task agree with the committed cells' own logs (seeds, advice, switches, training
return, the paired score gap to TD3), so a number quoted there recomputes from results/zoo/
(scripts/lab/zoo_tables.py prints both tables; interim_cells.py and seed_pairing.py the numbers behind them)."""

import importlib.util
import re
import sys

import pytest

from qdp.files import ROOT


def _lab(name: str):
    """scripts/lab/<name>.py as a module (scripts/lab on the path while it imports its siblings)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / "lab" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(ROOT / "scripts" / "lab"))
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(ROOT / "scripts" / "lab"))
    return module


interim_cells, seed_pairing, zoo_tables = (_lab(name) for name in ("interim_cells", "seed_pairing", "zoo_tables"))
TABLES = zoo_tables.HEADINGS
"""Each task's (cells table, frontier table): the line of docs/zoo.md that each table follows."""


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


def _seeds(cell: str) -> list[int]:
    """'0–9' or '0, 2, 3' as the seeds it names."""
    if "–" in cell:
        low, high = _span(cell)
        return list(range(int(low), int(high) + 1))
    return [int(x) for x in cell.split(",")]


COMPLETE = {"pendulum", "lunarlander"}
"""Tasks whose tables must quote every committed cell; the others' (a study still running, its run script committing
cells in the background) quote the cells named in their seeds column, each of which must be committed."""


@pytest.fixture(scope="module", params=sorted(TABLES))
def task(request):
    return request.param


@pytest.fixture(scope="module")
def quoted(task):
    """method -> the seeds docs/zoo.md's cells table quotes."""
    if TABLES[task][0] not in (ROOT / "docs" / "zoo.md").read_text():
        pytest.fail(f"docs/zoo.md has no {task} cells table ('{TABLES[task][0]}'): scripts/lab/zoo_tables.py --task "
                    f"{task} prints it")
    return {_method(row[0]): _seeds(row[1]) for row in _rows(TABLES[task][0])}


@pytest.fixture(scope="module")
def cells(task, quoted):
    """The per-seed numbers of the quoted cells (all committed cells of a complete task)."""
    logs = interim_cells.committed_logs("zoo", task)
    if not logs:
        pytest.skip(f"no zoo {task} cells are committed")
    frame = interim_cells.per_seed(logs, window=10)
    committed = {m: sorted(part["seed"]) for m, part in frame.groupby("method")}
    for method, seeds in quoted.items():
        assert set(seeds) <= set(committed.get(method, [])), f"{method}: docs quote seeds {seeds}, committed " \
                                                              f"{committed.get(method, [])}"
    if task in COMPLETE:
        assert quoted == committed, f"docs/zoo.md's {task} cells table leaves out or repeats committed cells"
    keep = [s in quoted.get(m, []) for m, s in zip(frame["method"], frame["seed"])]
    return frame[keep].groupby("method")


def _check(method, advice, switches, cells):
    run = cells.get_group(method)
    assert _span(advice) == (run["advice"].min(), run["advice"].max()), f"{method}: advice {advice}"
    assert _number(switches) == run["switches"].median(), f"{method}: switches {switches}"


def test_the_cells_table_recomputes_from_the_logs(task, cells):
    rows = _rows(TABLES[task][0])
    assert len(rows) == len(cells), f"docs/zoo.md's {task} cells table repeats a method"
    for cell, _seeds_cell, advice, switches, final in rows:
        method = _method(cell)
        run = cells.get_group(method)
        _check(method, advice, switches, cells)
        median, spread = re.fullmatch(r"(\S+) \((.+)\)", final).groups()
        assert _number(median) == round(run["final_return"].median()), f"{method}: median return {median}"
        assert _span(spread) == (round(run["final_return"].min()), round(run["final_return"].max())), method


def test_the_frontier_table_recomputes_from_the_logs(task, cells):
    rows = _rows(TABLES[task][1])
    assert len(rows) == len(cells) - ("td3" in cells.groups)  # every method but TD3, the score's zero
    for _rule, cell, advice, switches, _score in rows:
        _check(_method(cell), advice, switches, cells)


def test_the_frontier_s_score_gaps_recompute_from_the_logs(task, quoted, cells):
    _study, metrics = seed_pairing.committed_metrics("zoo", task)
    metrics = metrics[[s in quoted.get(m, []) for m, s in zip(metrics["method"], metrics["seed"])]]
    rows = _rows(TABLES[task][1])
    methods = [_method(cell) for _rule, cell, *_ in rows]
    table = seed_pairing.pairing_table(metrics, [(m, "td3") for m in methods if "td3" in quoted],
                                       seed_pairing.READINGS["final_score"][0][1])
    table = table.set_index("method") if len(table) else table
    for method, (*_, score) in zip(methods, rows):
        if score == "—":  # fewer than 3 seeds in common with TD3: no interval to give
            assert method not in table.index, f"{method}: the logs pair it with TD3, docs/zoo.md says —"
            continue
        mean, low, high = (_number(x) for x in re.fullmatch(r"(\S+) \[(\S+), (\S+)\]", score).groups())
        got = table.loc[method, ["difference", "paired_low", "paired_high"]].to_numpy()
        assert abs(got - [mean, low, high]).max() <= 0.0005 + 1e-9, f"{method}: docs {score}, logs {got.round(4)}"


def test_the_tables_are_what_zoo_tables_prints(task, quoted, cells):
    """docs/zoo.md quotes scripts/lab/zoo_tables.py (of the quoted cells) row for row, the order aside: a row edited
    by hand, or a script that drifted from what the tests above accept, fails here."""
    printed = zoo_tables.tables("zoo", task, window=10, only=quoted)
    for heading, lines in zip(TABLES[task], printed):
        doc = {"|".join(row) for row in _rows(heading)}
        want = {"|".join(c.strip() for c in line.strip().strip("|").split("|")) for line in lines[2:]}
        assert doc == want, f"{heading}: docs only {sorted(doc - want)}; zoo_tables only {sorted(want - doc)}"
