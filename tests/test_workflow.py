"""The Snakemake DAG: lint, dry runs, config validation that names the key, shipped experts never rebuilt."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from qdp.study.layout import train_rule
from qdp.study.manifest import check

ROOT = Path(__file__).resolve().parent.parent
SNAKEMAKE = shutil.which("snakemake", path=str(Path(sys.executable).parent)) or "snakemake"


def dry_run(*args):
    result = subprocess.run([SNAKEMAKE, "-n", *args], cwd=ROOT, capture_output=True, text=True, timeout=300)
    result.text = result.stdout + result.stderr
    return result


def scheduled_jobs(text: str) -> dict[str, int]:
    """The 'Job stats' table of a dry run as {rule: count}."""
    lines = text[text.index("Job stats:"):].splitlines()[3:]
    jobs = {}
    for line in lines:
        parts = line.split()
        if len(parts) != 2 or parts[0] == "total":
            break
        jobs[parts[0]] = int(parts[1])
    return jobs


def test_default_profile_never_schedules_shipped_experts():
    # a profile name no run has used, so runs left in results/ by an earlier study schedule nothing away
    result = dry_run("--config", "tasks=[pendulum]", "name=dry_run_test", "--", "reports/all")
    assert result.returncode == 0, result.text
    jobs = scheduled_jobs(result.text)
    assert "pretrain_expert" not in jobs
    assert jobs[train_rule((0, 1, 2))] == 4


def test_config_typo_fails_before_any_job_naming_the_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ntasks: [pendulum]\nmethods: [td3]\nseeds: [0]\nseedz: [1]\n")
    result = dry_run(f"--configfile={bad}", "reports/all")
    assert result.returncode != 0
    assert "seedz" in result.text


def test_config_wrong_type_names_the_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ntasks: [pendulum]\nmethods: [td3]\nseeds: [0]\nseed_group: two\n")
    result = dry_run(f"--configfile={bad}", "reports/all")
    assert result.returncode != 0 and "seed_group" in result.text


def test_unknown_task_in_config_is_named(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ntasks: [pendullum]\nmethods: [td3]\nseeds: [0]\n")
    result = dry_run(f"--configfile={bad}", "reports/all")
    assert result.returncode != 0 and "unknown task 'pendullum'" in result.text


@pytest.mark.parametrize("extra, names", [
    ("seeds: [0, 0, 1]\n", ["seeds", "non-unique"]),
    ("seeds: [0]\nset: {advice.query_rule: bernoulli}\n",
     ["`set` gives advice.query_rule", "in a variant's own `set`"]),
    ("seeds: [0]\ntask_set: {pendulum: {advice.advantage_loss: true}}\n", ["`task_set.pendulum` gives"]),
    ("seeds: [0]\nvariants: {v: {method: qdp-hrl, task_set: {pendulum: {advice.query_rule: bernoulli}}}}\n",
     ["`variants.v.task_set.pendulum` gives advice.query_rule", "another method on pendulum"]),
    ("seeds: [0]\nset: {td3.hidden: 0}\n", ["td3.hidden", "must be > 0"]),
    ("seeds: [0]\nset: {total_steps: 100}\n", ["`set` gives total_steps", "the study's `steps`"]),
    ("seeds: [0]\nvariants: {v: {method: td3, set: {seeds: [3]}}}\n", ["`variants.v.set` gives seeds"]),
    ("seeds: [0]\nset: {td3.actor_lr: -1}\n", ["td3.actor_lr"]),
])
def test_values_a_job_would_refuse_fail_the_dry_run(tmp_path, extra, names):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ntasks: [pendulum]\nmethods: [td3]\n" + extra)
    result = dry_run(f"--configfile={bad}", "reports/all")
    assert result.returncode != 0
    for name in names:
        assert name in result.text, result.text[-2000:]


@pytest.mark.parametrize("text, problem", [
    ("", "does not start"),
    ("profile: ci\nmissing.png\t0\n", "missing.png is missing or empty"),
])
def test_manifest_check_finds_problems(tmp_path, text, problem):
    manifest = tmp_path / "all"
    manifest.write_text(text)
    assert any(problem in p for p in check(manifest))


def test_manifest_check_accepts_complete(tmp_path):
    figure = tmp_path / "f.png"
    figure.write_bytes(b"x")
    (tmp_path / "all").write_text(f"profile: ci\n{figure}\t1\n")
    assert check(tmp_path / "all") == []


def test_report_must_show_every_figure_and_the_claims(tmp_path):
    import pandas as pd

    from conftest import png_header
    from qdp.study.report import build

    figure = png_header(tmp_path / "pendulum_reward.png", 864)
    other = png_header(tmp_path / "pendulum_success.png", 864)
    page = tmp_path / "index.html"
    claims = pd.DataFrame({"id": ["x"], "task": ["pendulum"], "source": ["Fig. 4"], "kind": ["less"],
                           "metric": ["convergence"], "text": ["t"], "paper_value": [None], "seeds": [3],
                           "ours": [1.0], "ci_low": [0.5], "ci_high": [2.0], "censored": [0],
                           "verdict": ["reproduced"]})
    build(page, "ci", ["pendulum"], {"pendulum_reward": figure}, {}, {"claims": claims}, {}, {})
    (tmp_path / "all").write_text(f"profile: ci\n{figure}\t1\n{page}\t1\n")
    assert check(tmp_path / "all") == []
    (tmp_path / "all").write_text(f"profile: ci\n{figure}\t1\n{other}\t1\n{page}\t1\n")
    assert any("lacks figure pendulum_success.png" in p for p in check(tmp_path / "all"))


def test_variant_with_mistyped_key_fails_before_any_job(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ntasks: [pendulum]\nmethods: [td3, v1]\nseeds: [0]\n"
                   "variants: {v1: {method: qdp-hrl, set: {advice.advantage_wieght: 1.0}}}\n")
    result = dry_run(f"--configfile={bad}", "reports/all")
    assert result.returncode != 0 and "advice.advantage_wieght" in result.text


def test_zoo_caps_take_their_task_budget():
    result = dry_run("--configfile=config/zoo.yaml", "-p", "--force", "--",
                     "results/zoo/pendulum/qdp-cap-low/seed0/episodes.csv",
                     "results/zoo/pendulum/qdp-cap-high/seed5/episodes.csv",
                     "results/zoo/lunarlander/qdp-cap-low/seed0/episodes.csv",
                     "results/zoo/lunarlander/qdp-cap-high/seed4/episodes.csv")
    assert result.returncode == 0, result.text
    assert "advice.advice_cap=200" in result.text and "advice.advice_cap=400" in result.text
    lunar = [line for line in result.text.splitlines() if "qdp train --task lunarlander" in line]
    assert len(lunar) == 2 and all("--total-steps 100000" in line for line in lunar)  # one seed per job there
    assert any("--seeds 0 --" in line and "advice.advice_cap=2400" in line for line in lunar)
    assert any("--seeds 4 --" in line and "advice.advice_cap=4800" in line for line in lunar)


def test_ablation_variants_pass_their_overrides():
    # --force: print the job even where a local run already made the file
    result = dry_run("--configfile=config/ablation_advantage.yaml", "-p", "--force", "--",
                     "results/ablation_advantage/pendulum/qdp-l1-both/seed0/episodes.csv")
    assert result.returncode == 0, result.text
    assert "--method qdp-hrl" in result.text and "advice.advantage_critics=both" in result.text


def test_replication_profile_plans_per_task_seeds_and_matches_phrl_after_qdp_hrl():
    # -p shows the shell commands
    # --forceall: the plan is the same whether or not the runs are shipped (a forced rule alone plans only the
    # jobs a target still needs: with Walker2d's QDP-HRL runs shipped, not their retraining nor match_advice)
    result = dry_run("--configfile=config/replication.yaml", "-p", "--forceall", "--",
                     "results/replication/walker2d/phrl-matched/seed2/episodes.csv",
                     "results/replication/pendulum/td3/seed9/episodes.csv")
    assert result.returncode == 0, result.text
    jobs = scheduled_jobs(result.text)
    # walker2d (phase three: one seed per job): qdp-hrl's five seeds (matched against) and phrl-matched's seed 2
    assert jobs.get(train_rule((2,))) == 2 and all(jobs.get(train_rule((s,))) == 1 for s in (0, 1, 3, 4))
    assert jobs.get(train_rule(range(5, 10))) == 1 and jobs.get("match_advice") == 1
    assert "--seeds 2 " in result.text and "--seeds 5 6 7 8 9 " in result.text
    assert "--total-steps 1000000" in result.text and "td3.compile=True" in result.text
    assert "--set $(cat results/replication/walker2d/phrl-matched/matched_advice.sets)" in result.text


def test_replication_plans_phase_three_hardcore_jobs_of_one_seed_at_a_million_steps_compiled():
    result = dry_run("--configfile=config/replication.yaml", "-p", "--forceall", "--",
                     "results/replication/bipedal_hardcore/qdp-hrl/seed3/episodes.csv")
    assert result.returncode == 0, result.text
    hardcore = [line for line in result.text.splitlines() if "qdp train --task bipedal_hardcore" in line]
    assert len(hardcore) == 1 and "--seeds 3 --total-steps 1000000 " in hardcore[0], hardcore
    assert "td3.hidden_dtype=float32 td3.compile=True" in hardcore[0]  # Walker2d's phase-three path


def _shipped_cells(study: str):
    listed = subprocess.run(["git", "ls-files", f"results/{study}"], cwd=ROOT, capture_output=True, text=True)
    return sorted(p for p in listed.stdout.split() if p.endswith("/episodes.csv"))


@pytest.mark.parametrize("study", ["replication", "zoo"])
def test_shipped_cells_are_not_trained_again_unless_forced(study):
    # the zoo's too: its report is rebuilt from a fresh clone without training (issue 30), its random@ cells'
    # matched_advice files committed with them
    cells = _shipped_cells(study)
    if not cells:
        pytest.skip(f"no {study} runs are committed yet")
    result = dry_run(f"--configfile=config/{study}.yaml", "--", *cells)
    assert result.returncode == 0, result.text
    assert "Nothing to be done" in result.text, result.text  # no train job, no match_advice job
    rule = train_rule(range(5))  # the first seed group of a 5-seed task
    first = next(c for c in cells if "/seed0/" in c and "/pendulum/" in c)
    forced = dry_run(f"--configfile=config/{study}.yaml", "--forcerun", rule, "--", first)
    assert forced.returncode == 0, forced.text
    assert scheduled_jobs(forced.text) == {rule: 1}, forced.text


def test_a_missing_subexpert_never_costs_the_expert(tmp_path):
    # issue 33 item 2: with subexpert.pt gone, the DAG used to plan pretrain_expert, and Snakemake deleted the
    # task's expert.pt and expert.json before the job ran. Now the plan is refused, naming the file to restore.
    experts = tmp_path / "experts"
    shutil.copytree(ROOT / "experts" / "pendulum", experts / "pendulum", ignore=shutil.ignore_patterns("run"))
    (experts / "pendulum" / "subexpert.pt").unlink()
    config = tmp_path / "study.yaml"
    config.write_text(f"name: dry_run_test\ntasks: [pendulum]\nmethods: [qdp-subhrl]\nseeds: [0]\n"
                      f"seed_group: 1\nexperts_dir: {experts}\n")
    args = (f"--configfile={config}", "--", "results/dry_run_test/pendulum/qdp-subhrl/seed0/episodes.csv")
    result = dry_run(*args)
    assert result.returncode != 0
    assert "subexpert.pt missing while expert.pt, expert.json exist" in result.text, result.text
    assert "git checkout --" in result.text and (experts / "pendulum" / "expert.pt").exists()
    # all three gone: the task is pretrained as before; all three there: nothing is
    for name in ("expert.pt", "expert.json"):
        (experts / "pendulum" / name).unlink()
    assert scheduled_jobs(dry_run(*args).text).get("pretrain_expert") == 1


def test_a_schema_error_is_one_short_message(tmp_path):
    """jsonschema's message ends in a dump of the whole config (up to ~200 lines): the workflow says the key and the
    problem in one line, and the whole output stays short."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ntasks: [pendulum]\nmethods: [td3]\nseeds: [0]\nseed_group: two\n")
    result = dry_run(f"--configfile={bad}", "reports/all")
    assert result.returncode != 0 and len(result.text.splitlines()) < 15, result.text
    assert "study config: seed_group: 'two' is not of type 'integer'" in result.text
