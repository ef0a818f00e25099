"""The zoo's LunarLander cells that the replication also trained (`qdp-hrl`, `td3`: the same method, seed and
config but for total_steps) equal the replication's phase-two cells over their first 100k steps, column for
column, though trained at other commits, in 300k-step jobs, some resumed from checkpoints: the engine, its seeding
and resuming change nothing between them (docs/zoo.md). Every committed pair is compared."""

import subprocess

import pandas as pd
import pytest

from qdp.files import ROOT

SAME = {"qdp-hrl": "qdp-hrl", "td3": "td3"}  # zoo method -> the replication's


def _pairs():
    listed = subprocess.run(["git", "ls-files", "results/zoo/lunarlander"], cwd=ROOT, capture_output=True,
                            text=True).stdout.split()
    out = []
    for path in listed:
        parts = path.split("/")
        if parts[-1] == "episodes.csv" and parts[3] in SAME:
            other = ROOT / "results" / "replication" / "lunarlander" / SAME[parts[3]] / parts[4]
            if (other / "episodes.csv").exists():
                out.append((ROOT / path).parent.relative_to(ROOT).as_posix())
    return out


def _same_prefix(short: pd.DataFrame, long: pd.DataFrame) -> bool:
    columns = [c for c in short.columns if c in long.columns and c != "wall_time"]
    return short[columns].equals(long[columns].iloc[:len(short)].reset_index(drop=True))


@pytest.mark.parametrize("cell", _pairs() or [pytest.param(None, marks=pytest.mark.skip("no shared cells"))])
def test_a_zoo_cell_is_the_replication_s_first_100k_steps(cell):
    zoo = ROOT / cell
    parts = zoo.parts
    replication = ROOT / "results" / "replication" / "lunarlander" / SAME[parts[-2]] / parts[-1]
    episodes, longer = pd.read_csv(zoo / "episodes.csv"), pd.read_csv(replication / "episodes.csv")
    assert _same_prefix(episodes, longer), f"{cell}: episodes differ from {replication}"
    # the zoo's run holds every episode that ended by its last step and no more
    assert episodes["step"].iloc[-1] <= 100_000 < longer["step"].iloc[len(episodes)]
    evals = pd.read_csv(zoo / "evals.csv")
    assert len(evals) == 10 and _same_prefix(evals, pd.read_csv(replication / "evals.csv")), f"{cell}: evals"
