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
    """The qdp modules `path` imports at run time, at module level or inside functions (`from qdp.x import y`
    counts qdp.x.y when that is a module, else qdp.x); imports under `if typing.TYPE_CHECKING:` do not count."""
    found, tree = set(), ast.parse(path.read_text())
    type_only = {id(n) for block in ast.walk(tree) if isinstance(block, ast.If) and "TYPE_CHECKING" in
                 ast.unparse(block.test) for stmt in block.body for n in ast.walk(stmt)}  # annotations only
    for node in ast.walk(tree):
        if id(node) in type_only:
            continue
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "qdp":
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                found.add(sub if sub in MODULES else node.module)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("qdp.")}
    return found & MODULES.keys()


GRAPH = {m: imports_of(p) - {m} for m, p in MODULES.items()}


def test_modules_are_found():
    assert {"qdp.engine.train", "qdp.engine.advice.pipeline", "qdp.study.report", "qdp.cli",
            "qdp.config"} <= MODULES.keys()
    assert "qdp.engine.advice.pipeline" in GRAPH["qdp.engine.train"]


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


def test_shared_modules_import_neither_wing():
    """The modules both wings use (config, tasks, wrappers, files, errors) sit below them: only the entry points
    (`cli`, `api`, `bench`) reach into a wing from the top of qdp/."""
    entry = ("qdp.engine", "qdp.study", "qdp.cli", "qdp.api", "qdp.bench")
    shared = {m for m in MODULES if m.count(".") == 1 and m not in entry}
    upward = sorted((m, d) for m in shared for d in GRAPH[m] if d.startswith(("qdp.engine", "qdp.study")))
    assert {"qdp.config", "qdp.tasks", "qdp.wrappers"} <= shared and upward == [], upward


def test_no_module_re_exports_another():
    """No shim: a module's `__all__` names only what it defines, and no import is kept for re-export (noqa F401)."""
    shims = []
    for name, path in MODULES.items():
        text = path.read_text()
        tree = ast.parse(text)
        defined = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
        defined |= {t.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets if isinstance(t, ast.Name)}
        for node in tree.body:
            if isinstance(node, ast.Assign) and any(getattr(t, "id", "") == "__all__" for t in node.targets):
                shims += [f"{name}: {v}" for v in ast.literal_eval(node.value) if v not in defined]
        shims += [f"{name}: {line.strip()}" for line in text.splitlines() if "F401" in line]
    assert shims == [], shims


def test_every_module_is_named_in_the_architecture_doc():
    """docs/architecture.md's tables name every module of qdp/ (as `name` in its wing's table or the top paragraph)."""
    doc = (ROOT / "docs" / "architecture.md").read_text()
    missing = sorted(m for m, p in MODULES.items() if p.stem != "__init__" and f"`{p.stem}`" not in doc)
    assert missing == [], f"not named in docs/architecture.md: {missing}"
