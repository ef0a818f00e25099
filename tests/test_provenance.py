"""qdp/provenance.py: a run's revision is '-dirty' only for changed code, not for what runs write (results/,
logs/, reports/), and its record names the changed paths."""

import subprocess
from types import SimpleNamespace

import qdp.provenance as provenance


def _git(repo, *args):
    subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True)


def _repo(tmp_path):
    (tmp_path / "qdp").mkdir()
    (tmp_path / "results" / "zoo").mkdir(parents=True)
    (tmp_path / "qdp" / "rule.py").write_text("x = 1\n")
    (tmp_path / "results" / "zoo" / "config.json").write_text("{}\n")
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "add", ".")
    _git(tmp_path, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "start")
    return tmp_path


def test_a_rewritten_result_is_not_a_modified_tree_but_changed_code_is(tmp_path, monkeypatch):
    repo = _repo(tmp_path)
    monkeypatch.setattr(provenance, "ROOT", repo)
    record = lambda: provenance.run_record({}, SimpleNamespace(name="pendulum"), None, {})  # noqa: E731
    assert not record()["git"].endswith("-dirty") and record()["git_changes"] == []

    (repo / "results" / "zoo" / "config.json").write_text('{"seeds": [0]}\n')  # what a trainer rewrites
    (repo / "qdp" / "untracked.py").write_text("y = 2\n")  # untracked: not part of any commit's tree
    assert not record()["git"].endswith("-dirty") and record()["git_changes"] == []
    assert provenance.git_revision().endswith("-dirty")  # without the run-output exclusions it would say so

    (repo / "qdp" / "rule.py").write_text("x = 2\n")
    assert record()["git"].endswith("-dirty") and record()["git_changes"] == ["qdp/rule.py"]


def test_a_report_counts_an_untracked_cell_in_a_shipped_study_and_not_an_ignored_one(tmp_path, monkeypatch):
    repo = _repo(tmp_path)
    monkeypatch.setattr(provenance, "ROOT", repo)
    (repo / ".gitignore").write_text("results/*\n!results/zoo/\nlogs/\n")
    _git(repo, "add", ".gitignore")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "ignore")
    for folder in ("results/default/pendulum/td3/seed0", "results/zoo/pendulum/td3/seed0", "logs"):
        (repo / folder).mkdir(parents=True, exist_ok=True)
    (repo / "results/default/pendulum/td3/seed0/episodes.csv").write_text("a\n")  # a study of one's own: ignored
    (repo / "logs" / "x.log").write_text("a\n")
    assert provenance.git_changes(("reports", "logs"), untracked=True) == []
    (repo / "results/zoo/pendulum/td3/seed0/episodes.csv").write_text("a\n")  # copied into a shipped study
    copied = ["results/zoo/pendulum/td3/seed0/episodes.csv"]
    assert provenance.git_changes(("reports", "logs"), untracked=True) == copied
    assert provenance.git_changes(("reports", "logs")) == []  # a trainer's record: tracked changes only


def test_outside_a_git_tree_the_revision_is_unknown(tmp_path, monkeypatch):
    monkeypatch.setattr(provenance, "ROOT", tmp_path)
    assert provenance.git_revision() == "unknown"


def test_a_run_record_asks_git_for_the_tree_s_changes_once(tmp_path, monkeypatch):
    repo = _repo(tmp_path)
    monkeypatch.setattr(provenance, "ROOT", repo)
    calls, run = [], subprocess.run

    def counted(args, **kw):
        calls.append(args[3])  # git -C <root> <verb>
        return run(args, **kw)

    monkeypatch.setattr(provenance.subprocess, "run", counted)
    (repo / "qdp" / "rule.py").write_text("x = 2\n")
    record = provenance.run_record({}, SimpleNamespace(name="pendulum"), None, {})
    assert record["git"].endswith("-dirty") and record["git_changes"] == ["qdp/rule.py"]
    assert sorted(calls) == ["rev-parse", "status"]


def test_a_run_record_names_the_cpu_it_ran_on(monkeypatch):
    # a study keeps one numeric path per task and records the CPU per cell: model, torch's capability, cores
    import torch

    monkeypatch.setattr(provenance, "git_changes", lambda ignore=(): [])
    versions = provenance.run_record({}, SimpleNamespace(name="pendulum"), None, {})["versions"]
    assert versions["cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    assert versions["cpu_model"] == provenance.cpu_model() and versions["cpu_model"] != ""
    assert versions["cpu_count"] >= 1
    assert provenance.cpu_description() == f"{versions['cpu_model']} ({versions['cpu_capability']})"
