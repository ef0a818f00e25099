"""The per-step loop reads nothing back from the device but the executed action (issue 3, `--device cuda`).

CI has no GPU, so this counts the calls that would block on one: every tensor-to-host read
(`item`, `tolist`, `numpy`, `cpu`, `bool`/`float`/`int` of a tensor) made during env steps that end no
episode. On CUDA each of them is a synchronisation; here they are counted on CPU tensors, which follow the
same code path. The optimisers' step counters are host tensors by design (torch keeps them there for a
non-capturable Adam) and are left out.
"""

import collections

import pytest
import torch

from conftest import TINY
from qdp.config import make_config
from qdp.engine.train import Trainer
from qdp.tasks import get_card

READS = ("item", "tolist", "numpy", "cpu", "__bool__", "__float__", "__int__", "__index__")


@pytest.fixture
def count_reads(monkeypatch):
    calls = collections.Counter()
    skip = set()

    def wrap(name):
        original = getattr(torch.Tensor, name)

        def counted(self, *args, **kwargs):
            if id(self) not in skip:
                calls[name] += 1
            return original(self, *args, **kwargs)

        monkeypatch.setattr(torch.Tensor, name, counted)

    for name in READS:
        wrap(name)
    return calls, skip


@pytest.mark.parametrize("method", ["td3", "phrl", "qdp-hrl"])
@pytest.mark.parametrize("path", ["eager", "functional"])
def test_steps_read_back_only_the_action(tmp_path, policy_file, count_reads, method, path):
    config = make_config({"task": "pendulum", "method": method, "seeds": (0, 1), "total_steps": 400, **TINY,
                          "td3.compile": False})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run",
                      expert=None if method == "td3" else policy_file("pendulum"))
    trainer.prepare()
    if path == "functional":
        # td3.compile's step, not compiled: the Python that torch.compile traces (compiling it is the
        # slow test in test_compiled_update.py)
        from qdp.engine.compiled_update import CompiledUpdate

        trainer.learner.compiled = CompiledUpdate(trainer.learner, compile=False)
    for _ in range(120):  # past learning start (50 steps), the first updates and the actor steps
        trainer.step_once()
    assert trainer.learner.updates > 0
    calls, skip = count_reads
    for opt in (trainer.learner.actor_opt, trainer.learner.critic_opt):
        skip.update(id(state["step"]) for state in opt.state.values())
    calls.clear()
    steps = 50  # Pendulum episodes are 200 steps: steps 121-170 end none
    for _ in range(steps):
        trainer.step_once()
    trainer.close()
    assert dict(calls) == {"cpu": steps, "numpy": steps}, dict(calls)  # action.cpu().numpy(), once a step


def test_the_novelty_ensemble_adds_no_read_back(tmp_path, policy_file, count_reads):
    """The ensemble's score, its rescoring of the window (at step 101) and its update stay on the device."""
    config = make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (0, 1), "total_steps": 400, **TINY,
                          "td3.compile": False, "advice.query_rule": "novelty", "advice.novelty_ensemble": 3})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run", expert=policy_file("pendulum"))
    trainer.prepare()
    for _ in range(80):  # past learning start (50 steps): the members' Adam states exist
        trainer.step_once()
    calls, skip = count_reads
    for opt in (trainer.learner.actor_opt, trainer.learner.critic_opt, trainer.advice.rule.ensemble.opt):
        skip.update(id(state["step"]) for state in opt.state.values())
    calls.clear()
    steps = 40  # steps 81-120: the window is rescored before step 101's score
    for _ in range(steps):
        trainer.step_once()
    trainer.close()
    assert trainer.advice.rule.ensemble.seen == 120
    assert dict(calls) == {"cpu": steps, "numpy": steps}, dict(calls)
