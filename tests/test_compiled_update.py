"""`td3.compile`: the functional update computes what the eager update computes, and shares its state."""

import pytest
import torch

from conftest import EAGER
from qdp.config import make_config
from qdp.engine.compiled_update import CompiledUpdate, adam_, chunk_size, missing_compiler
from qdp.engine.update import TD3Learner, native_bf16

E, B, OBS, ACT = 2, 16, 3, 2


EAGER_BF16 = {"td3.compile": False, "td3.hidden_dtype": "bfloat16"}


def _learner(method: str, compiled: bool | None, seeds=(0, 1), **sets) -> TD3Learner:
    """compiled None: eager modules; False: the functional step run eagerly; True: torch.compile'd."""
    config = make_config({**EAGER, "method": method, "seeds": seeds, "td3.batch_size": B, "td3.hidden": 32, **sets})
    learner = TD3Learner(config, OBS, ACT, torch.device("cpu"))
    if compiled is not None:
        learner.compiled = CompiledUpdate(learner, compile=compiled)
    return learner


def _updates(learners, method: str, n: int, seed: int, E: int = E) -> None:
    g = torch.Generator().manual_seed(seed)
    for i in range(n):
        batch = (torch.randn(E, B, OBS, generator=g), torch.rand(E, B, ACT, generator=g) * 2 - 1,
                 torch.randn(E, B, generator=g), torch.randn(E, B, OBS, generator=g),
                 (torch.rand(E, B, generator=g) < 0.2).float())
        noise = torch.randn(E, B, ACT, generator=g) * 0.2
        advised = None
        if method != "td3":
            advised = (torch.randn(E, B, OBS, generator=g), torch.rand(E, B, ACT, generator=g) * 2 - 1,
                       torch.tensor([True] + [i % 2 == 0] * (E - 1)))
        for learner in learners:
            learner.update(batch, noise, advised)


def _max_state_diff(a: TD3Learner, b: TD3Learner) -> float:
    sa, sb = a.state_dict(), b.state_dict()
    assert sa["updates"] == sb["updates"]
    worst = 0.0
    for part in ("actor", "critic", "actor_target", "critic_target"):
        for key in sa[part]:
            worst = max(worst, (sa[part][key] - sb[part][key]).abs().max().item())
    for part in ("actor_opt", "critic_opt"):
        assert sa[part]["state"].keys() == sb[part]["state"].keys()
        for i, state in sa[part]["state"].items():
            for key in ("exp_avg", "exp_avg_sq", "step"):
                worst = max(worst, (state[key] - sb[part]["state"][i][key]).abs().max().item())
    return worst


def test_adam_matches_torch_adam():
    p = torch.randn(5, 4)
    q = p.clone().requires_grad_()
    opt = torch.optim.Adam([q], lr=1e-2, betas=(0.8, 0.95), eps=1e-6)
    m, v = torch.zeros_like(p), torch.zeros_like(p)
    g = torch.Generator().manual_seed(0)
    for t in range(1, 6):
        grad = torch.randn(5, 4, generator=g)
        q.grad = grad.clone()
        opt.step()
        adam_([p], [grad], [m], [v], torch.tensor(1 - 0.8**t), torch.tensor(1 - 0.95**t), 1e-2, 0.8, 0.95, 1e-6)
    assert torch.allclose(p, q.detach(), atol=1e-7)
    assert torch.allclose(m, opt.state[q]["exp_avg"]) and torch.allclose(v, opt.state[q]["exp_avg_sq"])


@pytest.mark.parametrize("method,sets", [("td3", {}), ("qdp-hrl", {}),
                                         ("qdp-hrl", {"advice.advantage_critics": "both"})])
def test_functional_step_matches_the_eager_update(method, sets):
    eager, functional = _learner(method, None, **sets), _learner(method, False, **sets)
    _updates([eager, functional], method, 7, seed=3)  # 7 critic steps, 3 actor steps
    assert _max_state_diff(eager, functional) < 1e-6
    assert torch.allclose(eager.td_loss, functional.td_loss)


@pytest.mark.parametrize("method", ["td3", "qdp-hrl"])
def test_chunked_step_is_the_whole_step(method):
    # td3.compile_chunk: 3 seeds as chunks of 2 and 1 (views of the same tensors) give what one call gives
    seeds = (0, 1, 2)
    whole = _learner(method, False, seeds, **{"td3.compile_chunk": 3})
    chunked = _learner(method, False, seeds, **{"td3.compile_chunk": 2})
    _updates([whole, chunked], method, 5, seed=6, E=3)
    assert [c[0] for c in whole.compiled._chunks] == [slice(0, 3)]
    assert [c[0] for c in chunked.compiled._chunks] == [slice(0, 2), slice(2, 3)]
    assert _max_state_diff(whole, chunked) < 1e-6
    assert torch.allclose(whole.td_loss, chunked.td_loss)
    eager = _learner(method, None, seeds)
    _updates([eager], method, 5, seed=6, E=3)
    assert _max_state_diff(eager, chunked) < 1e-6


def test_chunk_0_takes_two_seeds_per_call_on_cpu():
    learner = _learner("td3", False, (0, 1, 2, 3, 4))
    _updates([learner], "td3", 1, seed=0, E=5)
    assert [c[0] for c in learner.compiled._chunks] == [slice(0, 2), slice(2, 4), slice(4, 5)]


def test_chunk_size_by_device_and_dtype():
    # float32 on CPU: at most 2 seeds per call; bfloat16: at most 4, in calls of even size; elsewhere one call
    assert [chunk_size(e, "cpu", "float32") for e in (1, 2, 3, 5, 8)] == [1, 2, 2, 2, 2]
    assert [chunk_size(e, "cpu", "bfloat16") for e in (1, 3, 4, 5, 6, 7, 8, 10)] == [1, 3, 4, 3, 3, 4, 4, 4]
    assert chunk_size(8, "cuda", "bfloat16") == 8
    assert chunk_size(8, "cpu", "bfloat16", chunk=1) == 1 and chunk_size(8, "cuda", "float32", chunk=2) == 2


def test_switching_paths_through_a_checkpoint_continues_the_same_run():
    eager, other = _learner("qdp-hrl", None), _learner("qdp-hrl", None)
    _updates([eager, other], "qdp-hrl", 3, seed=1)
    resumed = _learner("qdp-hrl", False)
    resumed.load_state_dict(other.state_dict())  # an eager run's checkpoint, resumed with td3.compile
    _updates([eager, resumed], "qdp-hrl", 4, seed=2)
    assert _max_state_diff(eager, resumed) < 1e-6


def test_the_default_is_the_fast_path():
    config = make_config({})
    assert config.td3.compile and config.td3.hidden_dtype == "bfloat16"
    assert config.threads == 1  # one thread: no collapse when the cores are shared (docs/performance.md)
    assert missing_compiler() is None  # this machine has g++ (CI installs it)
    learner = TD3Learner(make_config({"td3.hidden": 32}), OBS, ACT, torch.device("cpu"))
    native = native_bf16(torch.device("cpu"))  # bf16 where this CPU has it natively, else the float32 fallback
    assert learner.compiled is not None and learner.actor.hidden_dtype == (torch.bfloat16 if native else torch.float32)


@pytest.mark.parametrize("native", [True, False])
def test_bfloat16_falls_back_to_float32_where_the_cpu_has_none_and_says_so(monkeypatch, capsys, native):
    monkeypatch.setattr("qdp.engine.update.native_bf16", lambda device: native)
    learner = TD3Learner(make_config({"td3.hidden": 32, **EAGER_BF16}), OBS, ACT, torch.device("cpu"))
    err = capsys.readouterr().err
    if native:
        assert learner.actor.hidden_dtype == torch.bfloat16 and "bfloat16" not in err
    else:
        assert learner.actor.hidden_dtype == learner.critic.hidden_dtype == torch.float32
        assert "no native bfloat16 matmul" in err and "running float32 instead" in err
    assert learner.effective() == {"td3.hidden_dtype": "bfloat16" if native else "float32", "td3.compile": False}


def test_without_a_compiler_the_run_falls_back_to_eager_and_says_so(monkeypatch, capsys):
    monkeypatch.setattr("qdp.engine.compiled_update.missing_compiler", lambda: "tried g++")
    learner = TD3Learner(make_config({"td3.hidden": 32, "seeds": (0, 1)}), OBS, ACT, torch.device("cpu"))
    assert learner.compiled is None
    lines = [x for x in capsys.readouterr().err.splitlines() if "bfloat16" not in x]  # (a CPU without bf16 says so)
    line = "\n".join(lines)
    assert len(lines) == 1 and "no C++ compiler found (tried g++)" in line and "apt-get install g++" in line
    _updates([learner], "td3", 2, seed=0)  # the eager update runs
    assert learner.updates == 2


def test_compile_switch_builds_the_compiled_path():
    assert _learner("td3", None, **{"td3.compile": True}).compiled is not None
    assert _learner("td3", None).compiled is None


@pytest.mark.slow
def test_compiled_step_matches_the_eager_update():
    """torch.compile itself (about 30 s cold, a few seconds with inductor's cache)."""
    eager, compiled = _learner("qdp-hrl", None), _learner("qdp-hrl", True)
    chunked = _learner("qdp-hrl", True, **{"td3.compile_chunk": 1})
    _updates([eager, compiled, chunked], "qdp-hrl", 5, seed=4)
    assert _max_state_diff(eager, compiled) < 1e-6
    assert _max_state_diff(eager, chunked) < 1e-6


def test_warming_up_changes_no_number():
    """`warm_up` (a person's run, before its window opens) runs the step on copies: the state is as it was, and
    the updates after it are those of a learner that never warmed up."""
    warmed, cold = _learner("qdp-hrl", compiled=False), _learner("qdp-hrl", compiled=False)
    warmed.compiled._fn = lambda *args: calls.append(args[-1]) or CompiledUpdate._step(warmed.compiled, *args)
    calls = []
    warmed.compiled.warm_up(OBS, ACT, advised=True)
    cold.compiled._build()  # (what warm_up builds first: Adam's zero moments in the optimisers' state)
    assert calls == [False, True] and _max_state_diff(warmed, cold) == 0.0  # both graphs, nothing changed
    _updates([warmed, cold], "qdp-hrl", 4, seed=3)
    assert _max_state_diff(warmed, cold) == 0.0


@pytest.mark.slow
@pytest.mark.skipif(missing_compiler() is not None, reason="no C++ compiler for torch.compile's CPU backend")
def test_after_warming_up_the_first_updates_compile_nothing():
    from torch._dynamo.utils import counters

    learner = _learner("qdp-hrl", compiled=True)
    learner.compiled.warm_up(OBS, ACT, advised=True)
    graphs = counters["stats"]["unique_graphs"]
    _updates([learner], "qdp-hrl", 2, seed=4)  # a critic-only update, then one with the actor step
    assert counters["stats"]["unique_graphs"] == graphs
