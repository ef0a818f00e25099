"""A weak expert is noticed: `qdp pretrain` records and warns, `qdp train` and the DAG refuse to advise with it
unless advice.expert_check is false (qdp.expert_check)."""

import json

import pytest
from test_workflow import dry_run

from conftest import TINY, make_policy_file
from qdp.cli import main
from qdp.expert_check import problems
from qdp.files import file_sha256

RANDOM = {"eval_mean": 22.3, "eval_std": 5.0, "episodes": 20}


def entry(mean, std=3.0, sha="a", file="expert.pt", reached=False):
    return {"eval_mean": mean, "eval_std": std, "eval_returns": [mean] * 20, "sha256": sha, "file": file,
            "target_reached": reached}


def test_an_expert_must_be_clearly_above_random_and_the_subexpert_another_file():
    weak = {"expert": entry(30.4), "subexpert": entry(30.4, file="subexpert.pt"), "random": RANDOM}
    found = problems(weak, expert_target=3000.0)
    assert "scores 30.4 against the random policy's 22.3" in found["expert"][0]
    assert "same file as expert.pt" in found["subexpert"][0]
    # 3000 - 22.3 = 2977.7 -> a quarter of the way is 744.4: 700 above random is not enough, 800 is
    assert problems({"expert": entry(722.3), "random": RANDOM}, 3000.0)["expert"]
    assert problems({"expert": entry(822.3), "random": RANDOM}, 3000.0) == {"expert": [], "subexpert": []}
    # a noisy expert needs more than 3 standard errors: sd 2000 over 20 episodes -> 3 x 447 = 1342 > 800 above random
    assert problems({"expert": entry(822.3, std=2000.0), "random": RANDOM}, 3000.0)["expert"]
    assert problems({"expert": entry(30.4)}, 3000.0)["expert"] == []  # a record without `random`: not judged


def flagged_experts(folder, task="pendulum"):
    """expert.pt, subexpert.pt (the same file) and an expert.json that flags both, as a weak pretraining leaves."""
    folder.mkdir(parents=True, exist_ok=True)
    expert = make_policy_file(folder / "expert.pt", task)
    make_policy_file(folder / "subexpert.pt", task)
    sha = file_sha256(expert)
    record = {"task": task, "expert": entry(-1200.0, sha=sha), "subexpert": entry(-1200.0, sha=sha,
                                                                                    file="subexpert.pt"),
              "random": {"eval_mean": -1250.0, "eval_std": 200.0, "episodes": 20}}
    (folder / "expert.json").write_text(json.dumps(record))
    return folder


def test_train_refuses_a_flagged_expert_in_one_line_naming_the_override(tmp_path, capsys):
    experts = flagged_experts(tmp_path / "experts")
    args = ["train", "--task", "pendulum", "--method", "qdp-hrl", "--seeds", "0", "--total-steps", "300",
            "--expert", str(experts / "expert.pt"), "--set", *[f"{k}={v}" for k, v in TINY.items()]]
    assert main([*args, "--out", str(tmp_path / "refused")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) <= 2 and "scores -1200.0 against the random policy's -1250.0" in err[-1]
    assert "--set advice.expert_check=false" in err[-1] and not (tmp_path / "refused" / "seed0").exists()
    assert main([*args, "advice.expert_check=false", "--out", str(tmp_path / "anyway")]) == 0
    assert (tmp_path / "anyway" / "seed0" / "episodes.csv").exists()


def test_the_dag_refuses_a_flagged_expert_before_any_job(tmp_path):
    experts = flagged_experts(tmp_path / "experts" / "pendulum")
    study = tmp_path / "study.yaml"
    study.write_text(f"name: weak_expert_dry_run\ntasks: [pendulum]\nmethods: [td3, qdp-subhrl]\nseeds: [0]\n"
                     f"budget: ci\nexperts_dir: {experts.parent}\n")  # experts_dir/<task>/
    result = dry_run(f"--configfile={study}", "reports/all")
    assert result.returncode != 0
    line = next(x for x in result.text.splitlines() if "same file as expert.pt" in x)
    assert "pendulum/qdp-subhrl" in line and "advice.expert_check: false" in line
    study.write_text(study.read_text() + "set: {advice.expert_check: false}\n")
    assert dry_run(f"--configfile={study}", "reports/all").returncode == 0


@pytest.mark.slow
def test_pretrain_records_the_random_policy_and_warns(tmp_path, capsys):
    code = main(["pretrain", "--task", "pendulum", "--seeds", "0", "--total-steps", "400", "--eval-episodes", "2",
                 "--out", str(tmp_path / "experts"), "--set", *[f"{k}={v}" for k, v in TINY.items()]])
    assert code == 0
    record = json.loads((tmp_path / "experts" / "expert.json").read_text())
    assert record["random"]["episodes"] == 2 and set(record["problems"]) == {"expert", "subexpert"}
    err = capsys.readouterr().err
    assert bool(record["problems"]["expert"]) == ("qdp: warning: expert: the expert scores" in err)
