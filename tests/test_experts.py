"""Shipped experts: they load, fit their task, match their record's hash, and score as recorded."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from qdp.config import ConfigError
from qdp.evaluate import Evaluator, eval_reset_seeds
from qdp.policy_io import load_policy
from qdp.tasks import env_dims, get_card

EXPERTS = Path(__file__).resolve().parent.parent / "experts"
SHIPPED = sorted(p.parent.name for p in EXPERTS.glob("*/expert.json"))


@pytest.mark.parametrize("task", SHIPPED)
@pytest.mark.parametrize("name", ["expert", "subexpert"])
def test_shipped_expert_loads_and_matches_record(task, name):
    record = json.loads((EXPERTS / task / "expert.json").read_text())
    obs_dim, act_dim = env_dims(get_card(task))
    actor = load_policy(EXPERTS / task / f"{name}.pt", task, obs_dim, act_dim)  # checks the hash
    assert actor.sizes[0] == obs_dim and actor.sizes[-1] == act_dim
    assert record[name]["file"] == f"{name}.pt" and len(record[name]["eval_returns"]) >= 20


@pytest.mark.parametrize("task", SHIPPED)
def test_expert_reproduces_recorded_returns_on_recorded_seeds(task):
    record = json.loads((EXPERTS / task / "expert.json").read_text())
    obs_dim, act_dim = env_dims(get_card(task))
    actor = load_policy(EXPERTS / task / "expert.pt", task, obs_dim, act_dim)
    episodes = 3  # the first episodes of the record; the full check is `qdp evaluate` (slow for walkers)
    seeds = eval_reset_seeds(record["evaluation"]["first_reset_seed"], episodes)
    evaluator = Evaluator(get_card(task), 1, actor.weights[0].device)
    returns = evaluator.run(actor, seeds)["return_raw"][0]
    evaluator.close()
    np.testing.assert_allclose(returns, record["expert"]["eval_returns"][:episodes], rtol=1e-5, atol=1e-3)


@pytest.mark.parametrize("task", SHIPPED)
def test_expert_is_clearly_better_than_the_subexpert(task):
    # issue 4 "clearly better": the recorded means are more than two standard errors of their
    # difference apart (Welch, 20 episodes each)
    record = json.loads((EXPERTS / task / "expert.json").read_text())
    expert, sub = (np.array(record[name]["eval_returns"]) for name in ("expert", "subexpert"))
    se = np.sqrt(expert.var(ddof=1) / expert.size + sub.var(ddof=1) / sub.size)
    assert expert.mean() - sub.mean() > 2 * se, (expert.mean(), sub.mean(), se)


def test_changed_expert_file_fails_its_hash(tmp_path):
    task = "pendulum"
    shutil.copytree(EXPERTS / task, tmp_path / task, ignore=shutil.ignore_patterns("run", ".candidates"))
    path = tmp_path / task / "expert.pt"
    data = bytearray(path.read_bytes())
    data[-20] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(ConfigError, match="does not match the SHA-256"):
        load_policy(path, task, 3, 1)


@pytest.mark.slow
@pytest.mark.parametrize("task", SHIPPED)
def test_expert_reproduces_its_whole_record(task):
    record = json.loads((EXPERTS / task / "expert.json").read_text())
    obs_dim, act_dim = env_dims(get_card(task))
    for name in ("expert", "subexpert"):
        actor = load_policy(EXPERTS / task / f"{name}.pt", task, obs_dim, act_dim)
        episodes = len(record[name]["eval_returns"])
        evaluator = Evaluator(get_card(task), 1, actor.weights[0].device)
        returns = evaluator.run(actor, eval_reset_seeds(record["evaluation"]["first_reset_seed"], episodes))
        evaluator.close()
        np.testing.assert_allclose(returns["return_raw"][0], record[name]["eval_returns"], rtol=1e-6, atol=1e-4)


FRESH_SEED = 200_000
"""Reset seeds 200000... are used by no record (records use 100000...)."""


@pytest.mark.slow
@pytest.mark.parametrize("task", SHIPPED)
def test_expert_on_fresh_seeds_is_within_two_standard_errors(task):
    # issue 4: the recorded mean carries over to episodes it was not measured on; the standard error
    # is that of the difference of two 20-episode means
    record = json.loads((EXPERTS / task / "expert.json").read_text())
    obs_dim, act_dim = env_dims(get_card(task))
    means = {}
    for name in ("expert", "subexpert"):
        actor = load_policy(EXPERTS / task / f"{name}.pt", task, obs_dim, act_dim)
        recorded = np.array(record[name]["eval_returns"])
        evaluator = Evaluator(get_card(task), 1, actor.weights[0].device)
        fresh = evaluator.run(actor, eval_reset_seeds(FRESH_SEED, recorded.size))["return_raw"][0]
        evaluator.close()
        se = np.sqrt(recorded.var(ddof=1) / recorded.size + fresh.var(ddof=1) / fresh.size)
        assert abs(fresh.mean() - recorded.mean()) <= 2 * se, (name, fresh.mean(), recorded.mean(), se)
        means[name] = recorded.mean()
    assert means["expert"] > means["subexpert"]
