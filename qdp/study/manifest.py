"""Check a reports manifest: every file it lists exists and is non-empty (used by CI)."""

from __future__ import annotations

import sys
from pathlib import Path


def check(manifest: Path) -> list[str]:
    """Problems found in a manifest (empty list when it is complete)."""
    manifest = Path(manifest)
    if not manifest.is_file():
        return [f"manifest {manifest} does not exist"]
    lines = manifest.read_text().splitlines()
    if not lines or not lines[0].startswith("profile: "):
        return [f"manifest {manifest} does not start with 'profile: '"]
    problems = []
    entries = [line.split("\t")[0] for line in lines[1:] if line.strip()]
    if not entries:
        problems.append(f"manifest {manifest} lists no files")
    for entry in entries:
        path = Path(entry)
        if not path.is_file() or path.stat().st_size == 0:
            problems.append(f"{entry} is missing or empty")
    reports = [Path(e) for e in entries if e.endswith("index.html") and Path(e).is_file()]
    for page in reports:
        problems += check_report(page, [Path(e) for e in entries if e.endswith(".png")])
    return problems


def check_report(page: Path, figures: list[Path]) -> list[str]:
    """The HTML report must show every figure of the manifest and the claims table."""
    text = Path(page).read_text()
    problems = [f"{page} lacks figure {f.name}" for f in figures if f'alt="{f.name}"' not in text]
    if "<h2 id='claims'>" not in text:
        problems.append(f"{page} lacks the claims table")
    return problems


if __name__ == "__main__":
    found = check(Path(sys.argv[1]))
    for problem in found:
        print(problem, file=sys.stderr)
    print(f"manifest {sys.argv[1]}: {'complete' if not found else f'{len(found)} problem(s)'}")
    sys.exit(1 if found else 0)
