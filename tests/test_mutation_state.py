"""scripts/mutation_state.sh: mutmut's verdicts saved into results/mutation/ and restored into mutants/."""

import shutil
import subprocess
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent.parent / "scripts" / "mutation_state.sh"


def _run(repo: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(repo / "mutation_state.sh"), *args], cwd=repo, capture_output=True, text=True)


def test_verdicts_survive_a_fresh_checkout(tmp_path):
    repo = tmp_path / "repo"
    (repo / "mutants" / "qdp" / "engine").mkdir(parents=True)
    subprocess.run(["git", "init", "-q", str(repo)], check=True)
    shutil.copy(SCRIPT, repo)
    (repo / "mutants" / "mutmut-stats.json").write_text('{"tests": 1}')
    (repo / "mutants" / "qdp" / "engine" / "gates.py.meta").write_text('{"exit_code_by_key": {"m_1": 1}}')
    (repo / "mutants" / "qdp" / "engine" / "gates.py").write_text("# a mutated copy: regenerated, not saved")
    assert _run(repo, "save").returncode == 0
    saved = sorted(str(p.relative_to(repo)) for p in (repo / "results").rglob("*") if p.is_file())
    assert saved == ["results/mutation/mutmut-stats.json", "results/mutation/qdp/engine/gates.py.meta"]

    shutil.rmtree(repo / "mutants")  # a fresh machine
    restored = _run(repo, "restore")
    assert restored.returncode == 0 and "restored 2 files" in restored.stdout
    assert (repo / "mutants" / "qdp" / "engine" / "gates.py.meta").read_text() == '{"exit_code_by_key": {"m_1": 1}}'
    # files already in mutants/ are the newer state: restore leaves them
    (repo / "mutants" / "mutmut-stats.json").write_text('{"tests": 2}')
    assert "restored 0 files" in _run(repo, "restore").stdout
    assert (repo / "mutants" / "mutmut-stats.json").read_text() == '{"tests": 2}'


def test_nothing_to_save_or_restore_says_so(tmp_path):
    subprocess.run(["git", "init", "-q", str(tmp_path)], check=True)
    shutil.copy(SCRIPT, tmp_path)
    empty = _run(tmp_path, "save")
    assert empty.returncode == 1 and "nothing to save" in empty.stderr
    assert "mutmut starts a new pass" in _run(tmp_path, "restore").stdout
    assert _run(tmp_path, "load").returncode == 2


def test_the_score_counts_named_equivalents_out_and_hand_kills_in(tmp_path):
    import importlib.util
    from collections import Counter

    spec = importlib.util.spec_from_file_location("mutation_score", SCRIPT.parent / "mutation_score.py")
    score = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(score)
    doc = tmp_path / "testing.md"
    doc.write_text("- `qdp.a.x_f__mutmut_1`: equivalent (a reason)\n"
                   "- `qdp.a.x_f__mutmut_2`: killed by `tests/test_human.py::test_window` (outside the selection)\n"
                   "  - `qdp.a.x_f__mutmut_3`: killed by `tests/t.py::x` (indented: not a name line)\n")
    assert score.equivalent_named(doc) == {"qdp.a.x_f__mutmut_1"}
    assert score.killed_by_hand(doc) == {"qdp.a.x_f__mutmut_2": "tests/test_human.py::test_window"}
    # 10 mutants: 6 killed, 1 timeout, 1 by hand, 1 equivalent, 1 survivor -> (6 + 1 + 1) / (10 - 1)
    line = score.row("m.py", Counter({"killed": 6, "timeout": 1, "by hand": 1, "equivalent": 1, "survived": 1}))
    assert line == "| m.py | 10 | 7 | 1 | 1 | 1 | 0 | 0 | 88.9% |"
