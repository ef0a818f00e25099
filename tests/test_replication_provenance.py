"""Every shipped replication cell names the commit it was trained at (its config.json `git`, which the report's
provenance table shows), that commit is in this repository's history, no cell was trained from a modified tree,
and no cell was advised with its return gate closed."""

import json
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def test_every_shipped_cell_records_a_commit_of_this_history_and_a_clean_tree():
    listed = subprocess.run(["git", "ls-files", "results/replication"], cwd=ROOT, capture_output=True, text=True)
    records = sorted(p for p in listed.stdout.split() if re.search(r"/seed\d+/config\.json$", p))
    if not records:
        pytest.skip("no replication runs are committed")
    for path in records:
        commit = json.loads((ROOT / path).read_text())["git"]
        assert not commit.endswith("-dirty"), f"{path} was trained from a modified tree"
        known = subprocess.run(["git", "cat-file", "-e", f"{commit}^{{commit}}"], cwd=ROOT, capture_output=True)
        if known.returncode and Path(ROOT / ".git" / "shallow").exists():
            pytest.skip("a shallow clone holds no history to look the commits up in")
        assert known.returncode == 0, f"{path} records {commit[:12]}, which is not in this repository's history"


def test_no_shipped_cell_was_advised_with_its_return_gate_closed():
    """The paper's mechanics in every shipped cell's log: an episode has advice only if the gate was open when it
    began (the previous episode's R_episode, the moving-average return the gate reads, below the run's I_R), a run
    with an advice cap (phrl-matched) spends at most its cap, and a TD3 cell has none."""
    import pandas as pd

    from qdp import runfiles
    from qdp.config import upgrade

    listed = subprocess.run(["git", "ls-files", "results/replication"], cwd=ROOT, capture_output=True, text=True)
    logs = sorted(p for p in listed.stdout.split() if re.search(rf"/seed\d+/{re.escape(runfiles.EPISODES)}$", p))
    if not logs:
        pytest.skip("no replication runs are committed")
    for path in logs:
        run = pd.read_csv(ROOT / path)
        record = json.loads((ROOT / Path(path).with_name(runfiles.RECORD)).read_text())
        if path.split("/")[-3] == "td3":
            assert run["advice"].sum() == 0, f"{path}: TD3 was advised"
            continue
        advice = upgrade(record["config"])["advice"]  # a record written under the old key names reads as today's
        if advice.get("advice_cap") is not None:
            assert run["advice"].sum() <= advice["advice_cap"], f"{path}: spent past its cap {advice['advice_cap']}"
        gate = advice.get("return_gate")
        gate = record["task_card"]["return_gate"] if gate is None else gate
        closed = run["advice"].gt(0) & run["r_episode"].shift(1).ge(gate)
        assert not closed.any(), (f"{path}: episodes {run.loc[closed, 'episode'].tolist()[:5]} were advised after "
                                  f"an episode whose R_episode reached I_R = {gate}")
