"""The package's shape: no module of qdp imports one that imports it back (directly or through others), and
the engine wing imports nothing from the study wing."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
QDP = ROOT / "qdp"


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in QDP.rglob("*.py")}


def imports_of(path: Path) -> set[str]:
    """The qdp modules `path` imports, at module level or inside functions (`from qdp.x import y` counts
    qdp.x.y when that is a module, else qdp.x)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "qdp":
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                found.add(sub if sub in MODULES else node.module)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("qdp.")}
    return found & MODULES.keys()


GRAPH = {m: imports_of(p) - {m} for m, p in MODULES.items()}


def test_modules_are_found():
    assert {"qdp.engine.train", "qdp.engine.advice", "qdp.study.report", "qdp.cli", "qdp.config"} <= MODULES.keys()
    assert "qdp.engine.advice" in GRAPH["qdp.engine.train"]


def test_no_import_cycles():
    def reaches(start: str, goal: str) -> bool:
        seen, todo = set(), list(GRAPH[start])
        while todo:
            m = todo.pop()
            if m == goal:
                return True
            if m not in seen:
                seen.add(m)
                todo += GRAPH[m]
        return False

    cycles = sorted({tuple(sorted((a, b))) for a in GRAPH for b in GRAPH[a] if reaches(b, a)})
    assert cycles == [], cycles


def test_engine_does_not_import_the_study_side():
    crossing = sorted((m, d) for m, deps in GRAPH.items() if m.startswith("qdp.engine")
                      for d in deps if d.startswith("qdp.study"))
    assert crossing == [], crossing
