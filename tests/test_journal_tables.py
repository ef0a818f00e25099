"""The lab journal's table of phase three's committed cells (docs/lab/journal.md, "Phase three (issue 58)") quotes
each cell as its own committed logs give it (scripts/lab/interim_cells.py --seeds prints the rows), so a number
there recomputes from results/replication/. A cell the runner committed and the journal does not list yet is not a
failure: the runner commits while a session works, and the table is written from that command's output."""

import re

import pytest

from qdp.files import ROOT
from tests.test_zoo_tables import interim_cells

JOURNAL = ROOT / "docs" / "lab" / "journal.md"
TABLES = {"walker2d": "### Phase three (issue 58): Walker2d at 10⁶ steps, cells in so far"}
"""Task -> the journal heading whose first table lists that task's phase-three cells."""


def journal_rows(heading: str) -> set[str]:
    """The data rows of the first Markdown table under the heading."""
    text = JOURNAL.read_text()
    assert heading in text, f"docs/lab/journal.md has no heading {heading!r}"
    rows, started = set(), False
    for line in text.split(heading, 1)[1].splitlines():
        if line.startswith("|"):
            started = True
            if not line.startswith("| method") and not line.startswith("|---"):
                rows.add(line.strip())
        elif started:
            break
    return rows


@pytest.mark.parametrize("task", sorted(TABLES))
def test_the_journal_quotes_each_phase_three_cell_as_its_logs_give_it(task):
    logs = interim_cells.committed_logs("replication", task)
    if not logs:
        pytest.skip(f"no replication {task} cells are committed")
    computed = {line for line in interim_cells.seed_rows(logs).splitlines()[2:]}
    quoted = journal_rows(TABLES[task])
    wrong = quoted - computed
    assert quoted, f"the journal's {task} table has no rows"
    assert wrong == set(), (f"rows in the journal's table that no committed cell gives (python scripts/lab/"
                            f"interim_cells.py --study replication --task {task} --seeds prints the cells' own): "
                            f"{sorted(wrong)}")


def test_the_plateau_reading_recomputes_the_journals_walker2d_numbers():
    """scripts/lab/plateau_reading.py, the referee's other reading the journal quotes for "QDP-HRL converges in
    about 1000 episodes": its per-seed episodes come from the committed cells, and a claim of another kind is
    refused by name."""
    import subprocess
    import sys

    script = str(ROOT / "scripts" / "lab" / "plateau_reading.py")
    if len(interim_cells.committed_logs("replication", "walker2d")) == 0:
        pytest.skip("no replication walker2d cells are committed")
    out = subprocess.run([sys.executable, script, "--claim", "walker_conv_qdp", "--fractions", "0.8"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    assert "margin 750-1250 episodes" in out
    quoted = re.search(r"80% of the seed's way from its start to its final level: episodes ([\d, ]+);", out)
    assert quoted and quoted.group(1) in JOURNAL.read_text(), f"the journal does not quote {out!r}"
    refused = subprocess.run([sys.executable, script, "--claim", "walker_score_td3"], cwd=ROOT, capture_output=True,
                             text=True)
    assert refused.returncode != 0 and "walker_score_td3 is a more claim" in refused.stderr
