"""The novelty rule's optional actor ensemble (advice.novelty_ensemble, ThriftyDAgger's): its score by hand, its
behaviour-cloning step on B_h, seed independence, the config checks, and a run that stops and resumes."""

import pandas as pd
import pytest
import torch

from conftest import TINY, full_and_resumed
from qdp.config import make_config
from qdp.engine.advice.ensemble import ActorEnsemble
from qdp.engine.buffers import AdviceBuffer
from qdp.errors import ConfigError
from qdp.tasks import get_card

CPU = torch.device("cpu")


def ensemble(seeds=(0, 1), members=2, obs_dim=3, act_dim=2, hidden=16, batch=8):
    stream = ActorEnsemble.batch_stream(seeds, members, batch, 64, CPU)
    return ActorEnsemble(seeds, members, obs_dim, act_dim, hidden, 1e-2, stream, CPU)


def advised(seeds: int, pairs: list[list[tuple[list[float], list[float]]]], obs_dim=3, act_dim=2) -> AdviceBuffer:
    """B_h holding, for seed k, the (obs, action) pairs in pairs[k] (a seed's list may be empty)."""
    human = AdviceBuffer(seeds, 100, obs_dim, act_dim, CPU)
    for i in range(max(len(p) for p in pairs)):
        obs = torch.tensor([p[i][0] if i < len(p) else [0.0] * obs_dim for p in pairs])
        act = torch.tensor([p[i][1] if i < len(p) else [0.0] * act_dim for p in pairs])
        human.add(obs, act, torch.tensor([i < len(p) for p in pairs]))
    return human


def test_the_score_is_the_members_action_variance_averaged_over_dimensions():
    ens = ensemble()
    with torch.no_grad():
        for p in ens.net.parameters():
            p.zero_()
        last = ens.net.biases[-1]  # groups: seed 0 members 0, 1; seed 1 members 0, 1; outputs tanh(bias)
        last[0, 0] = torch.atanh(torch.tensor([0.5, 0.1]))
        last[1, 0] = torch.atanh(torch.tensor([-0.5, 0.1]))
        last[2, 0] = last[3, 0] = torch.atanh(torch.tensor([0.3, -0.2]))
    # seed 0: dimension 0 at +-0.5 (variance 0.25), dimension 1 agreed (0): mean 0.125; seed 1's members agree
    torch.testing.assert_close(ens.disagreement(torch.zeros(2, 3)), torch.tensor([0.125, 0.0]))
    assert ens.actions(torch.zeros(2, 3)).shape == (2, 2, 2)


def test_a_rescored_window_lines_each_kept_state_up_with_its_score():
    from qdp.engine.advice import gates

    ens = ActorEnsemble((0, 1), 2, 3, 2, 16, 1e-2, ActorEnsemble.batch_stream((0, 1), 2, 8, 64, CPU), CPU, window=4)
    window = gates.empty_window(2, 4)
    for t in range(6):  # 3 states: a window of 4 with one empty slot; 6: the ring has wrapped
        window = gates.push(window, ens.score(torch.randn(2, 3) * 3))
        if t in (2, 5):  # the same members: the same scores in the same slots (and -inf kept where empty)
            assert torch.isinf(window[:, 0]).all() == (t == 2)
            torch.testing.assert_close(ens.rescore(window), window)
            assert not torch.equal(window[:, -1], window[:, -2])  # distinct scores: the slots are told apart
    with torch.no_grad():
        ens.net.biases[-1].add_(torch.tensor([0.0, 0.5, 0.0, -0.5]).view(4, 1, 1))  # members drift apart
    assert (ens.rescore(window) != window).all()


def test_members_fit_the_advice_and_disagree_where_none_was_given():
    torch.manual_seed(0)
    states = [[x / 10, -x / 10, 0.0] for x in range(-5, 6)]
    human = advised(1, [[(s, [0.5 * s[0], -0.3]) for s in states]])
    ens = ensemble(seeds=(0,), members=5, hidden=32)
    before = torch.stack([ens.disagreement(torch.tensor([s])) for s in states])
    for _ in range(400):
        ens.learn(human)
    for s in states:
        acts = ens.actions(torch.tensor([s])).detach()[0]  # (K, act_dim)
        torch.testing.assert_close(acts, torch.tensor([[0.5 * s[0], -0.3]]).expand(5, 2), atol=0.05, rtol=0)
    far = ens.disagreement(torch.tensor([[4.0, 4.0, 4.0]]))
    near = torch.stack([ens.disagreement(torch.tensor([s])) for s in states]).max()
    assert near < before.max() / 10 and far > 10 * near, (before, near, far)


def test_a_seed_without_advice_takes_no_step_and_seeds_do_not_share_members():
    pairs = [([0.1, 0.2, 0.3], [0.4, -0.4]), ([0.0, -0.1, 0.2], [-0.2, 0.1])]
    both, alone = ensemble(seeds=(0, 1)), ensemble(seeds=(1,))
    start = [p.detach().clone() for p in both.net.parameters()]
    for p, q in zip(both.net.parameters(), alone.net.parameters()):  # seed 1's members (groups 2, 3) as if alone
        torch.testing.assert_close(p[2:], q, rtol=0, atol=0)
    human = advised(2, [[], pairs])  # seed 0 has no advice yet
    for _ in range(20):
        both.learn(human)
        alone.learn(advised(1, [pairs]))
    for p, p0, q in zip(both.net.parameters(), start, alone.net.parameters()):
        assert torch.equal(p[:2], p0[:2])  # seed 0 untouched
        assert not torch.equal(p[2:], p0[2:])  # seed 1 learned, exactly as it does alone
        torch.testing.assert_close(p[2:], q, rtol=1e-5, atol=1e-6)


def test_the_ensemble_keys_are_checked():
    ok = {"method": "qdp-hrl", "advice.query_rule": "novelty", "advice.novelty_ensemble": 3}
    assert make_config(ok).advice.novelty_ensemble == 3
    assert make_config({**ok, "advice.query_rule": "hysteresis"}).advice.query_rule == "hysteresis"
    for bad, match in (({"advice.novelty_ensemble": 1}, "one member has nothing to disagree with"),
                       ({"advice.query_rule": "qdp"}, "novelty and hysteresis rules only; advice.query_rule is qdp"),
                       ({"advice.advantage_loss": False}, "only a run with advice.advantage_loss=true keeps"),
                       ({"advice.ensemble_hidden": 0}, r"advice\.ensemble_hidden' must be > 0")):
        with pytest.raises(ConfigError, match=match):
            make_config({**ok, **bad})


def test_a_run_with_the_ensemble_asks_and_resumes_to_the_uninterrupted_logs(tmp_path, policy_file):
    expert = policy_file("pendulum")
    config = make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (0, 1), "total_steps": 900, **TINY,
                          "advice.query_rule": "novelty", "advice.novelty_ensemble": 3, "advice.rule_window": 100,
                          "advice.target_rate": 0.1})
    full, cut = full_and_resumed(tmp_path, config, get_card("pendulum"), stop=400, expert=expert)
    for seed in (0, 1):
        a = pd.read_csv(full / f"seed{seed}" / "episodes.csv").drop(columns="wall_time")
        b = pd.read_csv(cut / f"seed{seed}" / "episodes.csv").drop(columns="wall_time")
        pd.testing.assert_frame_equal(a, b)
        # about the target rate of its steps asked for (the gate stays open on an untrained agent): the rescored
        # window keeps the rate where the members' falling scores alone would pass ~2% of steps
        assert 0.07 < a["queries"].sum() / 800 < 0.14
