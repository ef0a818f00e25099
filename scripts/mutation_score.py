"""The mutation score per module from mutmut's results (run `make mutants` first; docs/testing.md).

Reads `mutmut results --all true` (one line per mutant: name and status) and prints a Markdown table: per
module the mutants, killed, killed by hand, survived, without a test, and the score
(killed + by hand) / (all - equivalent),
where the equivalent mutants are those named in docs/testing.md's list (a line `- name: equivalent ...`).
A survivor that a test outside mutmut's selection kills (a slow or display-driven file, or one added while a pass
ran: editing a selected file resets every function it covers) is named with its test (a line
`- name: killed by tests/file.py::test`) and counted in the column "by hand"; --check runs each such mutant
through mutmut's trampoline against its test (in mutants/, with the test file copied from tests/) and fails
unless every one is killed. With --survivors it lists every survivor not yet named, with its diff.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
from collections import Counter, defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MUTMUT = Path(sys.executable).parent / "mutmut"
KILLED = {"killed", "timeout", "segfault", "caught by type check"}


def results() -> dict[str, str]:
    if not MUTMUT.is_file():
        sys.exit(f"mutation_score: no mutmut at {MUTMUT}: install it with "
                 "`pip install -c constraints.txt -e '.[mutation]'` (`make mutants` does)")
    if not (ROOT / "mutants").is_dir():
        sys.exit("mutation_score: no mutants/ here (a fresh checkout): `scripts/mutation_state.sh restore` puts the "
                 "saved pass (results/mutation/) back, or `make mutants` runs one")
    out = subprocess.run([str(MUTMUT), "results", "--all", "true"], cwd=ROOT, capture_output=True, text=True,
                         check=True).stdout
    statuses = {}
    for line in out.splitlines():
        name, _, status = line.strip().partition(": ")
        if name and status:
            statuses[name] = status
    return statuses


def module_of(mutant: str) -> str:
    """qdp.engine.advice.pipeline.xǁAdviceǁact__mutmut_3 -> qdp/engine/advice/pipeline.py"""
    dotted = mutant.split(".x")[0] if ".x" in mutant else mutant.rsplit(".", 1)[0]
    return dotted.replace(".", "/") + ".py"


def equivalent_named(doc: Path) -> set[str]:
    if not doc.is_file():
        return set()
    return set(re.findall(r"^- `?([\w.ǁ]+__mutmut_\d+)`?: equivalent", doc.read_text(), flags=re.M))


def killed_by_hand(doc: Path) -> dict[str, str]:
    """The survivors docs/testing.md names as killed by a test outside the selection: mutant -> pytest node id."""
    if not doc.is_file():
        return {}
    return dict(re.findall(r"^- `?([\w.ǁ]+__mutmut_\d+)`?: killed by `([^`]+)`", doc.read_text(), flags=re.M))


def check_by_hand(by_hand: dict[str, str]) -> list[str]:
    """Run each named mutant against its test in mutants/; the mutants that the test does not kill."""
    for node in sorted({node.split("::")[0] for node in by_hand.values()}):
        shutil.copy2(ROOT / node, ROOT / "mutants" / node)  # the test as committed, not the pass's copy
    alive = []
    for name, node in sorted(by_hand.items()):
        env = os.environ | {"MUTANT_UNDER_TEST": name, "OMP_NUM_THREADS": "1"}
        run = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", node],
                             cwd=ROOT / "mutants", env=env, capture_output=True, text=True)
        verdict = {0: "SURVIVED", 1: "killed"}.get(run.returncode, f"error (pytest exit {run.returncode})")
        print(f"{name}: {verdict} by {node}", flush=True)
        if run.returncode != 1:
            alive.append(name)
    return alive


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--survivors", action="store_true", help="list every survivor with its diff")
    parser.add_argument("--doc", default=str(ROOT / "docs" / "testing.md"))
    parser.add_argument("--check", action="store_true",
                        help="run every mutant named 'killed by <test>' against that test (minutes)")
    args = parser.parse_args()
    statuses = results()
    if not statuses:
        raise SystemExit("no mutmut results here: run `make mutants` first")
    equivalent = equivalent_named(Path(args.doc))
    by_hand = {name: node for name, node in killed_by_hand(Path(args.doc)).items()
               if statuses.get(name) in ("survived", "no tests")}
    if args.check:
        alive = check_by_hand(by_hand)
        if alive:
            sys.exit(f"mutation_score: {len(alive)} mutant(s) named 'killed by' survive their test: {', '.join(alive)}")
    counts: dict[str, Counter] = defaultdict(Counter)
    for name, status in statuses.items():
        kind = status
        if status == "survived" and name in equivalent:
            kind = "equivalent"
        elif name in by_hand:
            kind = "by hand"
        counts[module_of(name)][kind] += 1
    print("| module | mutants | killed | by hand | survived | equivalent | no tests | not checked | score |")
    print("|---|---|---|---|---|---|---|---|---|")
    total = Counter()
    for module in sorted(counts):
        c = counts[module]
        total.update(c)
        print(row(module, c))
    print(row("**all**", total))
    if args.survivors:
        for name, status in statuses.items():
            if status in ("survived", "no tests") and name not in equivalent and name not in by_hand:
                diff = subprocess.run([str(MUTMUT), "show", name], cwd=ROOT, capture_output=True, text=True).stdout
                changed = [line for line in diff.splitlines() if line[:2] in ("- ", "+ ")]
                print(f"\n{name} ({status})\n" + "\n".join(changed))


def row(module: str, c: Counter) -> str:
    """A module's line; score = (killed + killed by hand) / (checked - equivalent)."""
    killed = sum(c[k] for k in KILLED)
    judged = sum(c.values()) - c["equivalent"] - c["not checked"]
    score = f"{100 * (killed + c['by hand']) / judged:.1f}%" if judged else "–"
    return (f"| {module} | {sum(c.values())} | {killed} | {c['by hand']} | {c['survived']} | {c['equivalent']} | "
            f"{c['no tests']} | {c['not checked']} | {score} |")


if __name__ == "__main__":
    main()
