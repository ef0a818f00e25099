"""The run's state owners: each part's state_dict round trip, and a checkpoint of the code before them loads."""

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch

from conftest import TINY, make_policy_file
from qdp.config import make_config
from qdp.engine.advice.pipeline import Advice, build_rule
from qdp.engine.buffers import AdviceBuffer, ReplayBuffer
from qdp.engine.episodes import EpisodeBook
from qdp.engine.rng import Stream, Streams
from qdp.engine.rundir import RunDir
from qdp.engine.train import Trainer
from qdp.errors import ConfigError
from qdp.tasks import get_card

DATA = Path(__file__).resolve().parent / "data"


def same(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, torch.Tensor):
        return torch.equal(a, b)
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b, equal_nan=True)
    return a == b


def test_replay_buffer_round_trip():
    a = ReplayBuffer(2, 5, 3, 1, torch.device("cpu"))
    for i in range(7):  # wraps: ptr 2, size 5
        a.add(torch.full((2, 3), float(i)), torch.full((2, 1), -i), torch.full((2,), i), torch.ones(2, 3),
              torch.zeros(2))
    b = ReplayBuffer(2, 5, 3, 1, torch.device("cpu"))
    b.load_state_dict(a.state_dict())
    assert (b.ptr, b.size) == (2, 5) and same(a.state_dict(), b.state_dict()) and torch.equal(a.obs, b.obs)


def test_advice_buffer_and_advice_round_trip():
    dev = torch.device("cpu")
    config = make_config({"method": "qdp-hrl"}).advice
    human = AdviceBuffer(2, 4, 3, 1, dev)
    human.add(torch.ones(2, 3), torch.ones(2, 1), torch.tensor([True, False]))
    def rule(prefill):
        return build_rule(dataclasses.replace(config, queue_prefill=prefill), (0, 1), 3, 1, -800.0, {}, dev)

    a = Advice(config, -800.0, 2, rule(3), None, human, dev)
    a.rule.queue[:, -1] = 2.5
    a.counters["asked"] += torch.tensor([1.0, 2.0])
    a.end_episodes([1], a.episode_counts(), np.array([-100.0, -200.0]))
    b = Advice(config, -800.0, 2, rule(0), None, AdviceBuffer(2, 4, 3, 1, dev), dev)
    b.load_state_dict(a.state_dict())
    assert same(a.state_dict(), b.state_dict())
    assert b.queries_total.tolist() == [0, 2] and np.isnan(b.r_episode[0]) and b.r_episode[1] == -200.0
    assert b.counters["asked"].tolist() == [1.0, 0.0]  # seed 1's episode ended: its counter was zeroed
    assert b.r_episode_t[1] == -200.0 and int(b.b_h.size[0]) == 1


def test_episode_book_streams_and_logs_round_trip(tmp_path):
    book = EpisodeBook(2)
    book.ep_return[:] = [1.5, -2.0]
    book.episode[:] = [3, 4]
    other = EpisodeBook(2)
    other.load_state_dict(book.state_dict())
    assert same(book.state_dict(), other.state_dict())
    streams = Streams(a=Stream((0, 1), "a", (2,), "normal", 4, torch.device("cpu")))
    streams["a"].next()
    copy = Streams(a=Stream((0, 1), "a", (2,), "normal", 4, torch.device("cpu")))
    copy.load_state_dict(streams.state_dict())
    assert torch.equal(copy["a"].next(), streams["a"].next())
    run = RunDir(tmp_path, (0, 1))
    run.episode_logs[0].write({c: 1 for c in run.episode_logs[0].columns})
    sizes = run.state_dict()
    run.episode_logs[0].write({c: 2 for c in run.episode_logs[0].columns})
    run.load_state_dict(sizes)  # the row written after the "checkpoint" is dropped
    assert run.state_dict() == sizes
    cut = r"records more log rows than \S*seed0/episodes.csv \(\d+ < \d+ bytes\) holds"
    with pytest.raises(ConfigError, match=cut):
        run.load_state_dict([[sizes["sizes"][0][0] + 5, 0], [0, 0]])  # cut below what a checkpoint recorded (old
    # checkpoints hold the sizes alone; today's also the rows' SHA-256, checked in tests/test_damage.py)


def test_a_checkpoint_of_the_code_before_the_parts_resumes_to_the_same_logs(tmp_path):
    # tests/data/checkpoint_v1: written by commit c340409 (Trainer attributes by name, advisor streams named by
    # their place in the chain) at step 250 of the run below, with its logs; resumed by today's code, the run
    # must end with the logs of an uninterrupted run
    expert = make_policy_file(tmp_path / "expert.pt", "pendulum")
    config = make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (0, 1), "total_steps": 900, **TINY,
                          "eval_every": 300, "advice.advisor_noise": 0.1, "advice.advisor_epsilon": 0.1,
                          "advice.advisor_abstain": 0.2, "rng_chunk": 16})
    whole = Trainer(config, get_card("pendulum"), tmp_path / "whole", expert=expert, checkpoint_every=250)
    whole.run()
    whole.close()
    out = tmp_path / "resumed"
    shutil.copytree(DATA / "checkpoint_v1", out / ".partial-s0-1")
    assert "format" not in torch.load(out / ".partial-s0-1" / "state.pt", weights_only=False)
    resumed = Trainer(config, get_card("pendulum"), out, expert=expert, checkpoint_every=250)
    resumed.run()
    resumed.close()
    for seed in (0, 1):
        for name in ("episodes.csv", "evals.csv"):
            a = pd.read_csv(tmp_path / "whole" / f"seed{seed}" / name).drop(columns="wall_time")
            b = pd.read_csv(out / f"seed{seed}" / name).drop(columns="wall_time")
            # the old log goes on without the columns added since (runlog.ADDED_COLUMNS), every other one equal
            assert set(a.columns) - set(b.columns) == ({"switches"} if name == "episodes.csv" else set())
            pd.testing.assert_frame_equal(a[b.columns], b)
