"""The package's shape: no module of qdp imports one that imports it back (directly or through others)."""

import ast
from pathlib import Path

QDP = Path(__file__).resolve().parent.parent / "qdp"


def imports_of(path: Path, modules: set[str]) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):  # module-level and function-level imports alike
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "qdp":
            parts = node.module.split(".")
            found |= {parts[1]} if len(parts) > 1 else {a.name for a in node.names}
        elif isinstance(node, ast.Import):
            found |= {a.name.split(".")[1] for a in node.names if a.name.startswith("qdp.")}
    return found & modules


def test_no_import_cycles():
    modules = {p.stem for p in QDP.glob("*.py")}
    graph = {m: imports_of(QDP / f"{m}.py", modules) - {m} for m in modules}

    def reaches(start: str, goal: str) -> bool:
        seen, todo = set(), list(graph[start])
        while todo:
            m = todo.pop()
            if m == goal:
                return True
            if m not in seen:
                seen.add(m)
                todo += graph[m]
        return False

    cycles = sorted({tuple(sorted((a, b))) for a in graph for b in graph[a] if reaches(b, a)})
    assert cycles == [], cycles
