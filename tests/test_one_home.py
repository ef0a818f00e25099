"""Facts spelt in one place: the run files' names and the run-writing defaults live in qdp.runfiles, and every
module of the package, every rule and every script reads them from there."""

import ast
import re
from pathlib import Path

import yaml

from qdp import runfiles

ROOT = Path(__file__).resolve().parent.parent
NAMES = {runfiles.EPISODES, runfiles.EVALS, runfiles.EVAL_RETURNS, runfiles.RECORD, runfiles.POLICY,
         runfiles.ADVICE_LOG, runfiles.CHECKPOINT, runfiles.JOURNAL}


def _spelt(path: Path) -> list[str]:
    """The run-file names a Python file spells as a string (an f-string's pieces included), docstrings aside."""
    tree = ast.parse(path.read_text())
    docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                  if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef)) and node.body
                  and isinstance(node.body[0], ast.Expr) and isinstance(node.body[0].value, ast.Constant)}
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docstrings:
            found += [name for name in NAMES if node.value.strip("/").endswith(name) and len(node.value) < 80]
    return found


def test_the_package_and_the_scripts_spell_no_run_file_name():
    sources = [p for p in [*ROOT.glob("qdp/**/*.py"), *ROOT.glob("scripts/**/*.py"), *ROOT.glob("analysis/*.py")]
               if p.name != "runfiles.py"]
    spelt = {str(p.relative_to(ROOT)): names for p in sources if (names := _spelt(p))}
    assert spelt == {}, f"run-file names spelt outside qdp/runfiles.py: {spelt}"


def test_the_rules_spell_no_run_file_name():
    for path in [ROOT / "Snakefile", *ROOT.glob("rules/*.smk")]:
        code = "\n".join(line.split("#")[0] for line in path.read_text().splitlines())
        hits = [name for name in NAMES if re.search(rf"[\"'/]{re.escape(name)}[\"']", code)]
        assert not hits, f"{path.name} spells {hits}: use qdp.runfiles"


def test_the_study_schema_s_checkpoint_default_is_the_engine_s():
    schema = yaml.safe_load((ROOT / "config" / "schema.yaml").read_text())
    assert schema["properties"]["checkpoint_every"]["default"] == runfiles.CHECKPOINT_EVERY
