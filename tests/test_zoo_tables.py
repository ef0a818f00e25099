"""The zoo's data files docs/zoo.md cites (docs/data/zoo_<task>_cells.csv and _frontier.csv) agree with the committed
cells' own logs (seeds, advice, switches, training return, the paired score gap to TD3), so a number quoted there
recomputes from results/zoo/ (scripts/lab/zoo_tables.py writes both files; interim_cells.py and seed_pairing.py
compute the numbers behind them)."""

import importlib.util
import sys

import pandas as pd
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
TASKS = ("pendulum", "lunarlander")
"""The zoo's complete tasks: their files must quote every committed cell."""


@pytest.fixture(scope="module", params=TASKS)
def task(request):
    return request.param


@pytest.fixture(scope="module")
def files(task):
    """The task's (cells, frontier) frames as committed under docs/data/."""
    paths = zoo_tables.paths("zoo", task)
    for path in paths:
        if not path.exists():
            pytest.fail(f"{path.relative_to(ROOT)} is missing: python scripts/lab/zoo_tables.py --task {task} --write")
    return tuple(pd.read_csv(path, keep_default_na=False, na_values=[""]) for path in paths)


@pytest.fixture(scope="module")
def cells(task):
    """The per-seed numbers of every committed cell of the task, by method."""
    logs = interim_cells.committed_logs("zoo", task)
    if not logs:
        pytest.skip(f"no zoo {task} cells are committed")
    return interim_cells.per_seed(logs, window=10).groupby("method")


def _check(row, cells):
    run = cells.get_group(row["method"])
    assert (row["advice_min"], row["advice_max"]) == (run["advice"].min(), run["advice"].max()), row["method"]
    assert row["switches_median"] == run["switches"].median(), f"{row['method']}: switches"


def test_the_cells_file_recomputes_from_the_logs(files, cells):
    table = files[0]
    assert sorted(table["method"]) == sorted(cells.groups), "the cells file leaves out or repeats committed cells"
    for _, row in table.iterrows():
        run = cells.get_group(row["method"])
        assert [int(s) for s in str(row["seeds"]).split()] == sorted(run["seed"]), row["method"]
        _check(row, cells)
        final = run["final_return"]
        assert (row["return_median"], row["return_min"], row["return_max"]) == \
            (round(final.median()), round(final.min()), round(final.max())), row["method"]


def test_the_frontier_file_recomputes_from_the_logs(task, files, cells):
    table = files[1]
    assert sorted(table["method"]) == sorted(m for m in cells.groups if m != "td3")  # TD3 is the score's zero
    for _, row in table.iterrows():
        _check(row, cells)
    _study, metrics = seed_pairing.committed_metrics("zoo", task)
    pairs = [(m, "td3") for m in table["method"]]
    gaps = seed_pairing.pairing_table(metrics, pairs, seed_pairing.READINGS["final_score"][0][1]).set_index("method")
    for _, row in table.iterrows():
        if pd.isna(row["score_minus_td3"]):  # fewer than 3 seeds in common with TD3: no interval to give
            assert row["method"] not in gaps.index, f"{row['method']}: the logs pair it with TD3, the file has none"
            continue
        got = gaps.loc[row["method"], ["difference", "paired_low", "paired_high"]].to_numpy(dtype=float)
        want = row[["score_minus_td3", "paired_low", "paired_high"]].to_numpy(dtype=float)
        assert abs(got - want).max() <= 0.0005 + 1e-9, f"{row['method']}: file {want}, logs {got.round(4)}"


def test_the_files_are_what_zoo_tables_writes(task, files):
    """A row edited by hand, or a script that drifted from what the tests above accept, fails here."""
    for written, computed in zip(files, zoo_tables.tables("zoo", task, window=10)):
        pd.testing.assert_frame_equal(written.reset_index(drop=True), computed.reset_index(drop=True),
                                      check_dtype=False)
