"""Every shipped replication cell names the commit it was trained at (its config.json `git`, which the report's
provenance table shows), that commit is in this repository's history, and no cell was trained from a modified tree."""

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
