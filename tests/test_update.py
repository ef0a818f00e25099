"""The update step: TD targets, the advantage loss (eq. 9) and Polyak averaging, by hand."""

import pytest
import torch

from conftest import EAGER
from qdp.config import make_config
from qdp.engine.objectives import actor_objective, advantage_loss, polyak, td_loss
from qdp.engine.update import TD3Learner


def test_polyak_by_hand():
    target = [torch.tensor([0.0, 10.0])]
    online = [torch.tensor([1.0, 0.0])]
    polyak(target, online, 0.1)
    assert torch.allclose(target[0], torch.tensor([0.1, 9.0]))


def test_td_loss_by_hand():
    q = torch.tensor([[[1.0, 2.0], [0.0, 0.0]]])  # (E=1, 2 critics, B=2)
    y = torch.tensor([[1.0, 0.0]])
    # Q1: ((0)^2 + (2)^2)/2 = 2 ; Q2: (1 + 0)/2 = 0.5
    assert td_loss(q, y).item() == 2.5


def test_advantage_loss_sign_weight_clamp_and_mask():
    q_h = torch.tensor([[[3.0, 1.0]], [[3.0, 1.0]]])   # (E=2, C=1, B=2)
    q_pi = torch.tensor([[[1.0, 2.0]], [[1.0, 2.0]]])
    # advantages 2 and -1, mean 0.5; loss = -lambda * 0.5 for the active seed only
    loss = advantage_loss(q_h, q_pi, torch.tensor([True, False]), weight=0.5, clamp=None)
    assert loss.item() == -0.25
    clamped = advantage_loss(q_h, q_pi, torch.tensor([True, True]), weight=1.0, clamp=0.5)
    assert clamped.item() == -2 * (0.5 - 0.5) / 2


def _learner(**sets):
    config = make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (0,), "td3.hidden": 16, **EAGER, **sets})
    return TD3Learner(config, obs_dim=3, act_dim=1, device=torch.device("cpu"))


def test_advantage_loss_raises_q_of_advised_action_and_leaves_the_actor_alone():
    learner = _learner()
    g = torch.Generator().manual_seed(1)
    obs_h = torch.randn(1, 64, 3, generator=g)
    act_h = torch.ones(1, 64, 1)
    actor_before = [p.detach().clone() for p in learner.actor.parameters()]
    policy_act = learner.actor(obs_h).detach()
    gap_before = (learner.critic.q1(obs_h, act_h) - learner.critic.q1(obs_h, policy_act)).mean()
    opt = torch.optim.SGD(learner.critic.parameters(), lr=0.05)
    for _ in range(20):
        loss = advantage_loss(learner.critic.q1(obs_h, act_h).unsqueeze(1),
                              learner.critic.q1(obs_h, learner.actor(obs_h).detach()).unsqueeze(1),
                              torch.tensor([True]), 1.0, None)
        opt.zero_grad()
        loss.backward()
        assert all(p.grad is None for p in learner.actor.parameters())
        opt.step()
    gap_after = (learner.critic.q1(obs_h, act_h) - learner.critic.q1(obs_h, policy_act)).mean()
    assert gap_after > gap_before + 0.1  # gradient ascent on the advantage
    assert all(torch.equal(a, b) for a, b in zip(actor_before, learner.actor.parameters()))


def test_q1_mode_does_not_move_q2_through_the_advantage():
    learner = _learner(**{"advice.advantage_weight": 1.0})
    obs = torch.randn(1, 8, 3)
    q = learner.critic.q(obs, torch.zeros(1, 8, 1))
    loss = advantage_loss(learner.critic.q1(obs, torch.ones(1, 8, 1)).unsqueeze(1), q[:, :1], torch.tensor([True]),
                          1.0, None)
    loss.backward()
    w0 = learner.critic.weights[0].grad
    assert w0[0].abs().sum() > 0 and w0[1].abs().sum() == 0  # group 0 = Q1, group 1 = Q2 of seed 0


def test_actor_step_gives_no_critic_gradients():
    learner = _learner()
    learner._descend("actor", actor_objective, learner.nets(), torch.randn(1, 8, 3))
    assert all(p.grad is None for p in learner.critic.parameters())


def test_target_updates_record_no_autograd_history():
    """Polyak averaging runs outside autograd: the targets stay plain leaves (before 2026-12-17 the eager path
    recorded a LerpBackward node on every target parameter per actor update, a graph that grew with the run)."""
    learner = _learner(**{"td3.policy_delay": 1})
    batch = (torch.randn(1, 8, 3), torch.rand(1, 8, 1) * 2 - 1, torch.randn(1, 8), torch.randn(1, 8, 3),
             torch.zeros(1, 8))
    for _ in range(3):
        learner.update(batch, torch.zeros(1, 8, 1))
    targets = [*learner.actor_target.parameters(), *learner.critic_target.parameters()]
    assert all(p.grad_fn is None and not p.requires_grad for p in targets)


@pytest.mark.parametrize("path", ["eager", "functional"])
def test_the_critic_update_raises_the_advantage_of_advised_actions(path):
    """Through TD3Learner.update (critic_objective): with lambda > 0 the gap Q1(s, a_h) - Q1(s, pi(s)) on
    B_h's states grows more than with lambda = 0 from the same networks and batches (the sign of eq. 9)."""
    from qdp.engine.compiled_update import CompiledUpdate

    g = torch.Generator().manual_seed(3)
    B = 32
    batch = (torch.randn(1, B, 3, generator=g), torch.rand(1, B, 1, generator=g) * 2 - 1,
             torch.randn(1, B, generator=g), torch.randn(1, B, 3, generator=g), torch.zeros(1, B))
    noise = torch.zeros(1, B, 1)
    obs_h, act_h = torch.randn(1, B, 3, generator=g), torch.full((1, B, 1), 0.9)
    gaps = {}
    for weight in (0.0, 10.0):
        learner = _learner(**{"advice.advantage_weight": weight, "td3.batch_size": B, "td3.critic_lr": 1e-2})
        if path == "functional":
            learner.compiled = CompiledUpdate(learner, compile=False)
        before = (learner.critic.q1(obs_h, act_h) - learner.critic.q1(obs_h, learner.actor(obs_h))).mean().item()
        for _ in range(10):
            learner.update(batch, noise, (obs_h, act_h, torch.tensor([True])))
        with torch.no_grad():
            after = (learner.critic.q1(obs_h, act_h) - learner.critic.q1(obs_h, learner.actor(obs_h))).mean().item()
        gaps[weight] = after - before
    assert gaps[10.0] > gaps[0.0] + 0.2, gaps


def test_an_inactive_advice_batch_leaves_the_update_a_td3_update():
    """|B_h| < batch (active False): the critic update equals one without advice, bit for bit."""
    g = torch.Generator().manual_seed(4)
    batch = (torch.randn(1, 16, 3, generator=g), torch.rand(1, 16, 1, generator=g) * 2 - 1,
             torch.randn(1, 16, generator=g), torch.randn(1, 16, 3, generator=g), torch.zeros(1, 16))
    advised = (torch.randn(1, 16, 3, generator=g), torch.ones(1, 16, 1), torch.tensor([False]))
    with_h, without = _learner(**{"td3.batch_size": 16}), _learner(**{"td3.batch_size": 16})
    with_h.update(batch, torch.zeros(1, 16, 1), advised)
    without.update(batch, torch.zeros(1, 16, 1), None)
    assert all(torch.equal(a, b) for a, b in zip(with_h.critic.parameters(), without.critic.parameters()))


def test_td_targets_by_hand():
    """y = r + gamma (1 - terminated) min_i Q'_i(s', clip(pi'(s') + clip(eps, -c, c), -1, 1))."""
    from qdp.engine.objectives import td_targets

    class Actor:  # pi'(s') = 0.7 for every state
        def forward_with(self, params, obs):
            return torch.full((*obs.shape[:2], 1), 0.7)

    class Critic:  # Q'_1 = 10 a, Q'_2 = 20 a: the min picks Q'_1 for a > 0 and Q'_2 for a < 0
        def q(self, obs, act, params):
            return torch.stack([10 * act[..., 0], 20 * act[..., 0]], dim=1)

    rew = torch.tensor([[1.0, 1.0, 1.0, 2.0]])
    term = torch.tensor([[0.0, 0.0, 0.0, 1.0]])
    # noise 0.1 -> a 0.8; noise 2.0 clipped to c = 0.5 -> 1.2, then to the action bound 1.0;
    # noise -3 -> -0.5 + 0.7 = 0.2; the last transition is terminal: y = r
    noise = torch.tensor([[[0.1], [2.0], [-3.0], [0.1]]])
    y = td_targets(Actor(), Critic(), [], [], rew, torch.zeros(1, 4, 3), term, noise, gamma=0.5, noise_clip=0.5)
    assert torch.allclose(y, torch.tensor([[1 + 0.5 * 8.0, 1 + 0.5 * 10.0, 1 + 0.5 * 2.0, 2.0]]))
    # a negative next action: the min is Q'_2 (20 a)
    noise = torch.tensor([[[-0.5], [-0.5], [-0.5], [-0.5]]])
    actor_low = type("A", (), {"forward_with": lambda self, p, o: torch.full((*o.shape[:2], 1), -0.2)})()
    y = td_targets(actor_low, Critic(), [], [], rew, torch.zeros(1, 4, 3), term, noise, gamma=0.5, noise_clip=0.5)
    assert torch.allclose(y[0, 0], torch.tensor(1 + 0.5 * 20 * -0.7))
    # -0.8 - 0.5 = -1.3: clipped to the lower action bound -1.0 too, so Q'_2 = -20
    actor_lower = type("A", (), {"forward_with": lambda self, p, o: torch.full((*o.shape[:2], 1), -0.8)})()
    y = td_targets(actor_lower, Critic(), [], [], rew, torch.zeros(1, 4, 3), term, noise, gamma=0.5, noise_clip=0.5)
    assert torch.allclose(y[0, 0], torch.tensor(1 + 0.5 * 20 * -1.0))


def test_native_bf16_asks_onednn_on_cpu_and_trusts_other_devices(monkeypatch):
    from qdp.engine import update

    for answer in (True, False):
        monkeypatch.setattr(torch.ops.mkldnn, "_is_mkldnn_bf16_supported", lambda a=answer: a)
        assert update.native_bf16(torch.device("cpu")) is answer

    def broken():
        raise RuntimeError("no such op")
    monkeypatch.setattr(torch.ops.mkldnn, "_is_mkldnn_bf16_supported", broken)
    assert update.native_bf16(torch.device("cpu")) is True  # an unknown build keeps the config's precision
    monkeypatch.setattr(torch.ops.mkldnn, "_is_mkldnn_bf16_supported", lambda: False)
    assert update.native_bf16(torch.device("meta")) is True  # not a CPU: no check


def test_bf16_without_native_support_falls_back_to_float32_and_says_so(monkeypatch, capsys):
    from qdp.engine import update

    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0,), "td3.hidden": 8,
                          "td3.hidden_dtype": "bfloat16", "td3.compile": False})
    asked = []
    monkeypatch.setattr(update, "native_bf16", lambda device: asked.append(device) or False)
    learner = TD3Learner(config, obs_dim=3, act_dim=1, device=torch.device("cpu"))
    err = capsys.readouterr().err
    assert learner.hidden_dtype == "float32" and "no native bfloat16 matmul" in err
    assert torch.backends.cpu.get_cpu_capability() in err  # says which CPU capability it found
    assert asked == [torch.device("cpu")]  # about the run's device
    assert learner.effective() == {"td3.hidden_dtype": "float32", "td3.compile": False}  # what config.json records
    monkeypatch.setattr(update, "native_bf16", lambda device: True)
    native = TD3Learner(config, obs_dim=3, act_dim=1, device=torch.device("cpu"))
    assert native.hidden_dtype == "bfloat16"
    assert native.actor.hidden_dtype == native.critic.hidden_dtype == torch.bfloat16  # the nets compute in it
    assert capsys.readouterr().err == ""


def test_a_learner_lives_on_the_runs_device_and_its_td_loss_starts_at_zero():
    """The four nets and the per-seed TD loss (read at an episode's end, before any update too) on the run's device:
    built on `meta`, where a missing `.to(device)` shows (on CPU it would be a no-op)."""
    config = make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (0, 1, 2), "td3.hidden": 8, **EAGER})
    meta = TD3Learner(config, obs_dim=3, act_dim=1, device=torch.device("meta"))
    for net in (meta.actor, meta.critic, meta.actor_target, meta.critic_target):
        assert {p.device.type for p in net.parameters()} == {"meta"}
    assert meta.td_loss.device.type == "meta" and meta.td_loss.shape == (3,)
    cpu = TD3Learner(config, obs_dim=3, act_dim=1, device=torch.device("cpu"))
    assert torch.equal(cpu.td_loss, torch.zeros(3))


def test_compile_falls_back_to_eager_with_the_compilers_reason_and_is_built_otherwise(monkeypatch, capsys):
    """td3.compile on a CPU without a C++ compiler: the eager update, one line on stderr saying why, recorded in
    config.json's `effective`; with one, or on another device (no CPU compiler needed), the compiled step of this
    learner. CompiledUpdate itself is stubbed: building it compiles (~40 s; tests/test_compiled_update.py)."""
    from qdp.engine import compiled_update

    built = []
    monkeypatch.setattr(compiled_update, "CompiledUpdate", lambda learner: built.append(learner) or "compiled")
    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0,), "td3.hidden": 8, "td3.compile": True,
                          "td3.hidden_dtype": "float32"})
    monkeypatch.setattr(compiled_update, "missing_compiler", lambda: "no g++ on PATH")
    eager = TD3Learner(config, obs_dim=3, act_dim=1, device=torch.device("cpu"))
    assert capsys.readouterr().err == "qdp: " + compiled_update.NO_COMPILER.format(why="no g++ on PATH") + "\n"
    assert eager.compiled is None and built == []
    assert eager.effective() == {"td3.hidden_dtype": "float32", "td3.compile": False}
    monkeypatch.setattr(compiled_update, "missing_compiler", lambda: None)
    fast = TD3Learner(config, obs_dim=3, act_dim=1, device=torch.device("cpu"))
    assert fast.compiled == "compiled" and built == [fast] and fast.effective()["td3.compile"] is True
    monkeypatch.setattr(compiled_update, "missing_compiler", lambda: pytest.fail("asked off the CPU"))
    other = TD3Learner(config, obs_dim=3, act_dim=1, device=torch.device("meta"))
    assert other.compiled == "compiled" and built == [fast, other]
    assert capsys.readouterr() == ("", "")


@pytest.mark.parametrize("critics", ["q1", "both"])
def test_the_critic_objective_by_hand(critics):
    """critic_objective = sum over seeds of the TD loss - lambda * mean_b [Q_c(s, a_h) - Q_c(s, pi(s))] summed over
    the critics c it names (Q1 alone, or Q1 and Q2), only for the seeds whose B_h is full enough."""
    from qdp.engine.objectives import critic_objective

    config = make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (0, 1), "td3.hidden": 16, **EAGER,
                          "advice.advantage_critics": critics, "advice.advantage_weight": 0.7,
                          "advice.advantage_clamp": 0.02,
                          "td3.gamma": 0.9, "td3.target_noise_clip": 0.3})
    learner = TD3Learner(config, obs_dim=3, act_dim=1, device=torch.device("cpu"))
    g = torch.Generator().manual_seed(5)
    E, B = 2, 6
    obs, act = torch.randn(E, B, 3, generator=g), torch.rand(E, B, 1, generator=g) * 2 - 1
    rew, next_obs = torch.randn(E, B, generator=g), torch.randn(E, B, 3, generator=g)
    term = torch.tensor([[0.0, 1.0, 0.0, 0.0, 1.0, 0.0]] * E)
    noise = torch.randn(E, B, 1, generator=g)  # some beyond the clip of 0.3
    obs_h, act_h = torch.randn(E, B, 3, generator=g), torch.rand(E, B, 1, generator=g) * 2 - 1
    active = torch.tensor([True, False])
    loss, per_seed = critic_objective(learner.critic.parameter_list(), learner.nets(), (obs, act, rew, next_obs, term),
                                      noise, (obs_h, act_h, active), config)
    with torch.no_grad():
        next_act = (learner.actor_target(next_obs) + noise.clamp(-0.3, 0.3)).clamp(-1, 1)
        y = rew + 0.9 * (1 - term) * learner.critic_target.q(next_obs, next_act).min(dim=1).values
        td = ((learner.critic.q(obs, act) - y.unsqueeze(1)) ** 2).mean(dim=2).sum(dim=1)
        c = 1 if critics == "q1" else 2
        raw = (learner.critic.q(obs_h, act_h) - learner.critic.q(obs_h, learner.actor(obs_h)))[:, :c]
        gap = raw.clamp(-0.02, 0.02)  # advantage_clamp
        advantage = gap.mean(dim=2).sum(dim=1)
    assert (raw[0].abs() > 0.02).any() and (raw[0].abs() < 0.02).any()  # the clamp bites on some pairs, not all
    assert torch.allclose(per_seed, td) and not per_seed.requires_grad
    assert torch.allclose(loss, td.sum() - 0.7 * advantage[0], atol=1e-6)  # seed 1's B_h is not full: no term


def test_a_missing_compiler_names_what_inductor_tried(monkeypatch):
    from torch._inductor import config as inductor_config
    from torch._inductor import cpp_builder

    from qdp.engine.compiled_update import missing_compiler

    def no_compiler():
        raise RuntimeError("InvalidCxxCompiler")

    monkeypatch.setattr(cpp_builder, "get_cpp_compiler", no_compiler)
    with inductor_config.patch({"cpp.cxx": (None, "g++-none", "clang++-none")}):
        assert missing_compiler() == "tried g++-none, clang++-none"  # inductor's candidates, the unset one left out
    with inductor_config.patch({"cpp.cxx": "cc-none"}):
        assert missing_compiler() == "tried cc-none"
    monkeypatch.setattr(cpp_builder, "get_cpp_compiler", lambda: "g++")
    assert missing_compiler() is None


def test_the_compiled_update_chunks_seeds_on_cpu_only():
    from qdp.engine.compiled_update import chunk_size

    assert chunk_size(5, "cuda", "bfloat16") == 5 and chunk_size(5, "cuda", "float32", 2) == 2  # all at once
    assert [chunk_size(n, "cpu", "bfloat16") for n in (1, 4, 5, 6, 8)] == [1, 4, 3, 3, 4]  # even calls of <= 4
    assert [chunk_size(n, "cpu", "float32") for n in (1, 2, 3, 5)] == [1, 2, 2, 2]
    assert chunk_size(5, "cpu", "float32", chunk=5) == 5


def test_the_compiled_update_refuses_any_adam_but_the_plain_one():
    from qdp.engine.compiled_update import adam_state

    def opt(**kw):
        return torch.optim.Adam([torch.zeros(2, requires_grad=True)], lr=1e-3, **kw)

    for kw in ({"weight_decay": 0.1}, {"amsgrad": True}, {"maximize": True}):
        with pytest.raises(ValueError, match="^the compiled update implements plain Adam only$"):
            adam_state(opt(**kw), [])
    two = torch.optim.Adam([{"params": [torch.zeros(1, requires_grad=True)]},
                            {"params": [torch.zeros(1, requires_grad=True)]}])
    with pytest.raises(ValueError, match="plain Adam only"):
        adam_state(two, [])
    plain = opt()
    p = plain.param_groups[0]["params"][0]
    exp_avg, exp_avg_sq, steps = adam_state(plain, [p])
    assert steps[0].item() == 0.0 and steps[0].device.type == "cpu" and exp_avg[0].shape == exp_avg_sq[0].shape == (2,)
    assert plain.state[p]["exp_avg"] is exp_avg[0]  # the optimiser's own tensors: a checkpoint saves them


def test_the_compiled_update_asks_torch_compile_for_one_static_graph_and_cpu_kernels_behind_the_cpp_wrapper(
        monkeypatch):
    """The settings docs/performance.md measured (torch.compile is stubbed: compiling takes ~40 s): by default the
    step is compiled whole (a graph break fails loudly) for static shapes, on CPU through inductor's C++ wrapper, and
    dynamo may keep 64 graphs (several learners in one process)."""
    import torch._dynamo

    from qdp.engine import compiled_update

    asked = []
    monkeypatch.setattr(torch, "compile", lambda fn, **kw: asked.append((fn, kw)) or fn)
    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0,), "td3.hidden": 8, "td3.compile": False})
    learner = TD3Learner(config, obs_dim=3, act_dim=1, device=torch.device("cpu"))
    with torch._dynamo.config.patch(recompile_limit=8):  # (dynamo's config restores itself after)
        update = compiled_update.CompiledUpdate(learner)
        assert torch._dynamo.config.recompile_limit == 64
    (fn, kw), = asked
    assert fn == update._step and kw == {"dynamic": False, "fullgraph": True, "options": {"cpp_wrapper": True}}
    with torch._dynamo.config.patch(recompile_limit=100):
        compiled_update.CompiledUpdate(learner)
        assert torch._dynamo.config.recompile_limit == 100  # never lowered
    eager = compiled_update.CompiledUpdate(learner, compile=False)
    assert eager._fn == eager._step and len(asked) == 2  # the functional step as it is, nothing compiled
    elsewhere = TD3Learner(config, obs_dim=3, act_dim=1, device=torch.device("meta"))
    compiled_update.CompiledUpdate(elsewhere)
    assert asked[-1][1]["options"] is None  # off the CPU: inductor's own wrapper


def test_the_functional_adams_bias_corrections_are_torchs_to_the_last_bit():
    """torch.optim.Adam computes 1 - beta^t in Python floats (double): the functional update keeps the betas and
    the step counts in float64 on the device, counts critic steps every update and actor steps on the delayed
    ones, and rounds the corrections to float32 only at the end."""
    from qdp.engine.compiled_update import CompiledUpdate

    learner = _learner(**{"td3.policy_delay": 2, "td3.batch_size": 8})
    learner.critic_opt.param_groups[0]["betas"] = learner.actor_opt.param_groups[0]["betas"] = (0.9, 0.999)
    update = learner.compiled = CompiledUpdate(learner, compile=False)
    g = torch.Generator().manual_seed(0)
    for _ in range(4):  # a critic step every update, an actor step every second one
        batch = (torch.randn(1, 8, 3, generator=g), torch.rand(1, 8, 1, generator=g) * 2 - 1,
                 torch.randn(1, 8, generator=g), torch.randn(1, 8, 3, generator=g), torch.zeros(1, 8))
        learner.update(batch, torch.zeros(1, 8, 1), None)
    assert update._counts.tolist() == [4.0, 2.0]
    corrections = (1 - update._betas ** update._counts.unsqueeze(1)).float()
    expected = torch.tensor([[1 - 0.9 ** 4, 1 - 0.999 ** 4], [1 - 0.9 ** 2, 1 - 0.999 ** 2]]).float()
    assert torch.equal(corrections, expected)
