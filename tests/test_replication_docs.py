"""docs/replication.md's provenance table agrees with the shipped cells' own records (issue 28 item 5)."""

import json
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _documented() -> dict[tuple[str, str], str]:
    """(task, method) -> the 'trained at' cell of docs/replication.md's Provenance table."""
    text = (ROOT / "docs" / "replication.md").read_text()
    section = text[text.index("## Provenance"):]
    section = section[:section.index("\n## ", 1)]
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 4 and cells[0] not in ("task", "---"):
            for method in cells[1].split(","):
                rows[(cells[0], method.strip())] = cells[2]
    return rows


def test_the_docs_name_the_commit_every_shipped_cell_records():
    listed = subprocess.run(["git", "ls-files", "results/replication"], cwd=ROOT, capture_output=True, text=True)
    records = sorted(p for p in listed.stdout.split() if re.search(r"/seed\d+/config\.json$", p))
    if not records:
        pytest.skip("no replication runs are committed")
    documented = _documented()
    assert documented, "docs/replication.md has no Provenance table"
    for path in records:
        task, method = Path(path).parts[2:4]
        commit = json.loads((ROOT / path).read_text())["git"]
        assert (task, method) in documented, f"{path}: ({task}, {method}) is not in docs/replication.md's table"
        assert commit[:7] in documented[(task, method)], f"{path} records {commit[:12]}, the docs say " \
            f"{documented[(task, method)]}"
        assert not commit.endswith("-dirty"), f"{path} was trained from a modified tree"
