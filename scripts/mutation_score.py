"""The mutation score per module from mutmut's results (run `make mutants` first; docs/testing.md).

Reads `mutmut results --all true` (one line per mutant: name and status) and prints a Markdown table: per
module the mutants, killed, survived, without a test, timeouts and the score killed / (all - equivalent),
where the equivalent mutants are those named in docs/testing.md's list (a line `- name: equivalent ...`).
With --survivors it lists every surviving mutant and its diff, to explain or kill each.
"""

from __future__ import annotations

import argparse
import re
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--survivors", action="store_true", help="list every survivor with its diff")
    parser.add_argument("--doc", default=str(ROOT / "docs" / "testing.md"))
    args = parser.parse_args()
    statuses = results()
    if not statuses:
        raise SystemExit("no mutmut results here: run `make mutants` first")
    equivalent = equivalent_named(Path(args.doc))
    counts: dict[str, Counter] = defaultdict(Counter)
    for name, status in statuses.items():
        kind = "equivalent" if status == "survived" and name in equivalent else status
        counts[module_of(name)][kind] += 1
    print("| module | mutants | killed | survived | equivalent | no tests | not checked | score |")
    print("|---|---|---|---|---|---|---|---|")
    total = Counter()
    for module in sorted(counts):
        c = counts[module]
        total.update(c)
        print(row(module, c))
    print(row("**all**", total))
    if args.survivors:
        for name, status in statuses.items():
            if status in ("survived", "no tests") and name not in equivalent:
                diff = subprocess.run([str(MUTMUT), "show", name], cwd=ROOT, capture_output=True, text=True).stdout
                changed = [line for line in diff.splitlines() if line[:2] in ("- ", "+ ")]
                print(f"\n{name} ({status})\n" + "\n".join(changed))


def row(module: str, c: Counter) -> str:
    killed = sum(c[k] for k in KILLED)
    judged = sum(c.values()) - c["equivalent"] - c["not checked"]
    score = f"{100 * killed / judged:.1f}%" if judged else "–"
    return (f"| {module} | {sum(c.values())} | {killed} | {c['survived']} | {c['equivalent']} | {c['no tests']} | "
            f"{c['not checked']} | {score} |")


if __name__ == "__main__":
    main()
