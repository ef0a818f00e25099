"""The advisors' noise models and chain on hand-written draws (qdp.engine.advice.advisors)."""

import dataclasses
import warnings

import numpy as np
import pandas as pd
import torch

from conftest import TINY
from qdp.config import AdviceConfig, make_config
from qdp.engine.advice.advisors import (
    Abstain,
    Advisor,
    Delay,
    EpsilonRandom,
    GaussianNoise,
    PolicyAdvisor,
    Wrapper,
    build_advisor,
    legacy_stream_names,
)
from qdp.engine.advice.pipeline import Advice
from qdp.engine.networks import Actor
from qdp.engine.rng import training_streams
from qdp.engine.train import Trainer
from qdp.tasks import get_card

CPU = torch.device("cpu")
ASK = torch.ones(2, dtype=torch.bool)
AGENT = torch.zeros(2, 1)


class Scripted:
    """A stand-in for a Stream: next() returns the given tensors in turn."""

    def __init__(self, *draws):
        self.draws = [torch.tensor(d, dtype=torch.float32) for d in draws]

    def next(self):
        return self.draws.pop(0)


class Fixed(Advisor):
    """Always advises `action` (E, act_dim) and gives it where `given` says."""

    def __init__(self, action, given=(True, True)):
        self.action, self.given = torch.tensor(action), torch.tensor(given)
        self.ended, self.state = [], {"calls": 0}

    def __call__(self, obs, agent, ask, step):
        return self.action.clone(), self.given.clone()

    def end_episodes(self, done, returns=None):
        self.ended.append(list(done))

    def state_dict(self):
        return dict(self.state)

    def load_state_dict(self, state):
        self.state = dict(state)


class Echo(Advisor):
    """Advises the observation's first entry itself: shows which state the advisor was given."""

    def __call__(self, obs, agent, ask, step):
        return obs[:, :1].clone(), torch.ones(obs.shape[0], dtype=torch.bool)


def test_gaussian_noise_adds_std_times_the_draw_and_clips():
    noisy = GaussianNoise(Fixed([[0.5, -0.5], [0.9, 0.0]], (True, False)), 0.2, Scripted([[1.0, -1.0], [1.0, 2.0]]))
    advice, given = noisy(None, AGENT, ASK, 1)
    assert torch.allclose(advice, torch.tensor([[0.7, -0.7], [1.0, 0.4]]))  # 0.9 + 0.2 clipped to 1
    assert given.tolist() == [True, False]  # the inner advisor's answer, untouched
    low = GaussianNoise(Fixed([[-0.9]]), 1.0, Scripted([[-0.5]]))
    assert low(None, AGENT, ASK, 1)[0].tolist() == [[-1.0]]


def test_epsilon_random_replaces_advice_when_the_coin_is_below_epsilon():
    # coin draws: seed 0 below epsilon (random action), seed 1 exactly epsilon (kept)
    eps = EpsilonRandom(Fixed([[0.5, 0.5], [0.5, 0.5]], (True, False)), 0.3, Scripted([0.1, 0.3]),
                        Scripted([[0.0, 0.75], [1.0, 0.25]]))
    advice, given = eps(None, AGENT, ASK, 1)
    assert advice.tolist() == [[-1.0, 0.5], [0.5, 0.5]]  # uniform draw u -> 2u - 1
    assert given.tolist() == [True, False]


def test_abstain_withholds_when_the_coin_is_below_q():
    abstain = Abstain(Fixed([[0.5], [0.5]], (True, True)), 0.4, Scripted([0.39, 0.4]))
    advice, given = abstain(None, AGENT, ASK, 1)
    assert given.tolist() == [False, True] and advice.tolist() == [[0.5], [0.5]]
    inner_no = Abstain(Fixed([[0.5], [0.5]], (False, False)), 0.4, Scripted([0.9, 0.9]))
    assert inner_no(None, AGENT, ASK, 1)[1].tolist() == [False, False]  # cannot give what the inner withheld


def test_the_delay_model_answers_for_the_state_k_steps_earlier_and_abstains_before():
    delay = Delay(Echo(), 2, 2, 3, CPU)
    seen = []
    for t in range(5):
        obs = torch.full((2, 3), float(t))
        if t == 3:
            delay.end_episodes([1])  # seed 1's episode ended after step 2 (t = 2): t = 3 starts a new one
        advice, given = delay(obs, AGENT, ASK, t + 1)
        seen.append((advice[:, 0].tolist(), given.tolist()))
    assert [g for _, g in seen] == [[False, False], [False, False], [True, True], [True, False], [True, False]]
    assert [a[0] for a, _ in seen[2:]] == [0.0, 1.0, 2.0]  # seed 0: the state two steps earlier
    copy = Delay(Echo(), 2, 2, 3, CPU)
    copy.load_state_dict(delay.state_dict())
    assert copy.pos == delay.pos and torch.equal(copy.age, delay.age) and torch.equal(copy.history, delay.history)
    obs = torch.full((2, 3), 5.0)
    assert torch.equal(copy(obs, AGENT, ASK, 6)[0], delay(obs, AGENT, ASK, 6)[0])
    state = delay.state_dict()
    state["history"].fill_(-7.0)  # a state dict is a copy: the advisor goes on unchanged
    assert not (delay.history == -7.0).any()


def test_the_delay_model_of_one_step():
    delay = Delay(Echo(), 1, 1, 2, CPU)
    outs = [delay(torch.full((1, 2), float(t)), AGENT[:1], ASK[:1], t + 1) for t in range(3)]
    assert [g.tolist() for _, g in outs] == [[False], [True], [True]]
    assert [a.tolist() for a, _ in outs[1:]] == [[[0.0]], [[1.0]]]


def test_a_policy_advisor_acts_for_every_seed_and_always_answers():
    actor = Actor(3, 2, 8, [torch.Generator().manual_seed(0)])
    obs = torch.randn(4, 3, generator=torch.Generator().manual_seed(1))
    advice, given = PolicyAdvisor(actor, CPU)(obs, torch.zeros(4, 2), torch.zeros(4, dtype=torch.bool), 1)
    with torch.no_grad():
        expected = torch.stack([actor(o.view(1, 1, 3)).view(2) for o in obs])
    assert torch.allclose(advice, expected) and given.tolist() == [True] * 4


def test_the_chain_is_delay_then_noise_then_epsilon_then_abstain_with_its_own_streams():
    actor = Actor(3, 2, 8, [torch.Generator().manual_seed(0)])
    config = dataclasses.replace(AdviceConfig(), advisor_noise=0.1, advisor_epsilon=0.2, advisor_abstain=0.3,
                                 advisor_delay=4)
    advisor, streams = build_advisor(actor, config, (5, 6), 2, 16, CPU, obs_dim=3)
    chain = []
    while isinstance(advisor, Wrapper):
        chain.append(type(advisor).__name__)
        advisor = advisor.inner
    assert chain == ["Abstain", "EpsilonRandom", "GaussianNoise", "Delay"] and isinstance(advisor, PolicyAdvisor)
    assert {n: (s.kind, s.shape, len(s.generators), s.chunk) for n, s in streams.items()} == {
        "advisor_noise": ("normal", (2,), 2, 16), "advisor_eps_coin": ("uniform", (), 2, 16),
        "advisor_eps_action": ("uniform", (2,), 2, 16), "advisor_abstain": ("uniform", (), 2, 16)}
    outer, _ = build_advisor(actor, config, (5, 6), 2, 16, CPU, obs_dim=3)
    assert (outer.probability, outer.inner.epsilon, outer.inner.inner.std, outer.inner.inner.inner.k) == \
        (0.3, 0.2, 0.1, 4)
    plain, none = build_advisor(actor, AdviceConfig(), (5,), 2, 16, CPU)
    assert isinstance(plain, PolicyAdvisor) and none == {}
    backend = Fixed([[0.0, 0.0]])  # a backend that is not a policy (a person, a replay) is used as it is
    assert build_advisor(backend, AdviceConfig(), (5,), 2, 16, CPU) == (backend, {})


def test_the_advisor_chain_lives_on_the_runs_device():
    meta = torch.device("meta")
    actor = Actor(3, 2, 8, [torch.Generator().manual_seed(0)])
    config = dataclasses.replace(AdviceConfig(), advisor_noise=0.1, advisor_epsilon=0.2, advisor_abstain=0.3,
                                 advisor_delay=1)  # the shortest delay still delays
    advisor, streams = build_advisor(actor, config, (5, 6), 2, 16, meta, obs_dim=3)
    delay = advisor.inner.inner.inner
    assert isinstance(delay, Delay) and delay.k == 1 and delay.history.device.type == "meta"
    policy = delay.inner
    assert {p.device.type for p in policy.actor.parameters()} == {"meta"}
    assert {name: s.device.type for name, s in streams.items()} == {name: "meta" for name in streams}
    advice, given = policy(torch.zeros(2, 3, device=meta), torch.zeros(2, 2, device=meta), ASK.to(meta), 1)
    assert (advice.device.type, given.device.type, given.dtype, tuple(given.shape)) == \
        ("meta", "meta", torch.bool, (2,))


def test_wrappers_pass_the_hooks_and_nest_their_state():
    inner = Fixed([[0.0]])
    chain = Abstain(GaussianNoise(inner, 0.1, Scripted()), 0.5, Scripted())
    chain.end_episodes([0, 1])
    assert inner.ended == [[0, 1]]
    inner.state = {"calls": 3}
    assert chain.state_dict() == {"inner": {"inner": {"calls": 3}}}
    other = Fixed([[0.0]])
    Abstain(GaussianNoise(other, 0.1, Scripted()), 0.5, Scripted()).load_state_dict(chain.state_dict())
    assert other.state == {"calls": 3}


def test_legacy_stream_names_follow_the_old_chain_positions():
    every = dataclasses.replace(AdviceConfig(), advisor_noise=0.1, advisor_epsilon=0.2, advisor_abstain=0.3)
    assert legacy_stream_names(every) == {"advisor.0.coin": "advisor_abstain", "advisor.1.coin": "advisor_eps_coin",
                                          "advisor.1.action": "advisor_eps_action",
                                          "advisor.2.stream": "advisor_noise"}
    noise_only = dataclasses.replace(AdviceConfig(), advisor_noise=0.1)
    assert legacy_stream_names(noise_only) == {"advisor.0.stream": "advisor_noise"}
    assert legacy_stream_names(AdviceConfig()) == {}


def test_the_delay_model_composes_with_a_policy_advisor_in_a_run(policy_file, tmp_path):
    config = make_config({"task": "pendulum", "method": "phrl", "seeds": (0,), "total_steps": 400, **TINY,
                          "advice.bernoulli_p": 1.0, "advice.advisor_delay": 5})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run", expert=policy_file("pendulum"))
    trainer.run()
    trainer.close()
    episodes = pd.read_csv(tmp_path / "run" / "seed0" / "episodes.csv")
    # asked every step; the first 5 steps of each 200-step episode have no state 5 steps back: abstained
    assert (episodes["queries"] == 200).all() and (episodes["abstained"] == 5).all()


def test_the_advice_path_passes_start_interrupt_and_close_and_averages_the_known_r_episode():
    class Hooks(Fixed):
        def __init__(self):
            super().__init__([[0.0]] * 3, (True,) * 3)
            self.calls = []

        def start(self):
            self.calls.append("start")

        def interrupt(self):
            self.calls.append("interrupt")

        def close(self):
            self.calls.append("close")

    hooks = Hooks()
    advice = Advice(AdviceConfig(), 0.0, 3, None, hooks, None, CPU)
    advice.start(), advice.interrupt(), advice.close()
    assert hooks.calls == ["start", "interrupt", "close"]
    with warnings.catch_warnings():  # NaN before any episode ended, and no "mean of empty slice" in the log
        warnings.simplefilter("error")
        assert advice.mean_r_episode() != advice.mean_r_episode()
    advice.r_episode[:] = [float("nan"), 2.0, 5.0]
    assert advice.mean_r_episode() == 3.5
    silent = Advice(AdviceConfig(), 0.0, 3, None, None, None, CPU)  # TD3: no advisor
    silent.start(), silent.interrupt(), silent.close()


class Recorder(Advisor):
    """Advises zeros and remembers what it was called with."""

    def __init__(self):
        self.calls = []

    def __call__(self, obs, agent, ask, step):
        self.calls.append((obs.clone(), agent, ask, step))
        return torch.zeros(obs.shape[0], 1), torch.ones(obs.shape[0], dtype=torch.bool)


def test_every_noise_model_hands_the_agent_action_the_question_and_the_step_to_its_inner_advisor():
    obs, agent, ask = torch.ones(2, 3), torch.full((2, 1), 0.25), torch.tensor([True, False])
    for wrap in (lambda r: GaussianNoise(r, 0.1, Scripted([[0.0], [0.0]])),
                 lambda r: EpsilonRandom(r, 0.5, Scripted([0.9, 0.9]), Scripted([[0.0], [0.0]])),
                 lambda r: Abstain(r, 0.5, Scripted([0.9, 0.9])),
                 lambda r: Delay(r, 1, 2, 3, CPU)):
        recorder = Recorder()
        wrap(recorder)(obs, agent, ask, 17)
        _, seen_agent, seen_ask, seen_step = recorder.calls[0]
        assert seen_agent is agent and seen_ask is ask and seen_step == 17


class TakeOver(Advisor):
    """A person who may take over: remembers every call with its `may` mask and every episode end."""

    takes_over = True

    def __init__(self):
        self.calls, self.ends = [], []

    def __call__(self, obs, agent, ask, step, may=None):
        self.calls.append((obs.clone(), agent, ask, step, may))
        return torch.zeros(obs.shape[0], 1), torch.ones(obs.shape[0], dtype=torch.bool)

    def end_episodes(self, done, returns=None):
        self.ends.append((done, returns))


def test_every_noise_model_hands_a_take_over_advisor_its_may_mask_and_the_episodes_returns():
    obs, agent, ask, may = torch.ones(2, 3), torch.full((2, 1), 0.25), torch.tensor([True, False]), \
        torch.tensor([False, True])
    returns = torch.tensor([3.0, -1.0])
    for wrap in (lambda r: GaussianNoise(r, 0.1, Scripted([[0.0], [0.0]])),
                 lambda r: EpsilonRandom(r, 0.5, Scripted([0.9, 0.9]), Scripted([[0.0], [0.0]])),
                 lambda r: Abstain(r, 0.5, Scripted([0.9, 0.9])),
                 lambda r: Delay(r, 1, 2, 3, CPU)):
        person = TakeOver()
        wrapped = wrap(person)
        assert wrapped.takes_over
        wrapped(obs, agent, ask, 17, may)
        seen_obs, seen_agent, seen_ask, seen_step, seen_may = person.calls[0]
        assert seen_agent is agent and seen_ask is ask and seen_step == 17 and seen_may is may
        assert seen_obs.shape == obs.shape
        wrapped.end_episodes([1], returns)
        wrapped.end_episodes([0])
        assert person.ends == [([1], returns), ([0], None)]


def test_the_delay_model_keeps_its_state_on_the_runs_device_and_passes_episode_ends_on():
    meta = Delay(Echo(), 3, 2, 4, torch.device("meta"))
    assert meta.history.device.type == "meta" and meta.age.device.type == "meta"
    inner = Fixed([[0.0], [0.0]])
    Delay(inner, 2, 2, 1, CPU).end_episodes([1])
    assert inner.ended == [[1]]


def test_the_advice_path_checkpoints_its_advisors_state():
    def advice_with(advisor):
        return Advice(AdviceConfig(), 0.0, 2, None, advisor, None, CPU)

    first = Fixed([[0.0], [0.0]])
    first.state = {"calls": 5}
    second = Fixed([[0.0], [0.0]])
    advice_with(second).load_state_dict(advice_with(first).state_dict())
    assert second.state == {"calls": 5}


def test_the_qdp_rule_reads_the_critics_at_the_agents_action_of_several_dimensions():
    from qdp.engine.advice.pipeline import build_rule
    from qdp.engine.networks import TwinCritic

    critic = TwinCritic(3, 2, 8, [torch.Generator().manual_seed(s) for s in (0, 1)])
    obs = torch.tensor([[0.1, -0.2, 0.3], [1.0, 0.5, -0.5]])
    agent = torch.tensor([[0.9, -0.9], [-0.3, 0.6]])
    config = dataclasses.replace(AdviceConfig(), query_rule="qdp", queue_len=2)
    advice = Advice(config, 0.0, 2, build_rule(config, (0, 1), 3, 2, 0.0, {}, CPU), Fixed([[0.0]]), None, CPU)
    with torch.no_grad():
        ask = advice.rule.ask(advice.inputs(obs, agent, critic))
        q = torch.stack([critic.q(obs[k].view(1, 1, 3).repeat(2, 1, 1), agent[k].view(1, 1, 2).repeat(2, 1, 1))[k, :, 0]
                         for k in range(2)])
    assert ask.tolist() == [True, True]  # an empty queue blocks nothing, the gate is open before any episode
    assert torch.allclose(advice.rule.sums["disagreement"], q[:, 0] - q[:, 1])  # I(s) = Q1(s, a) - Q2(s, a)
    assert torch.allclose(advice.rule.queue[:, -1], q[:, 0] - q[:, 1])


def test_every_state_tensor_of_the_advice_path_and_buffers_lives_on_the_runs_device():
    from qdp.engine.buffers import AdviceBuffer, ReplayBuffer

    meta = torch.device("meta")
    replay, human = ReplayBuffer(2, 8, 3, 1, meta), AdviceBuffer(2, 8, 3, 1, meta)
    advice = Advice(AdviceConfig(), 0.0, 2, None, None, human, meta)
    tensors = {**{f"replay.{k}": getattr(replay, k) for k in ReplayBuffer.FIELDS},
               **{f"human.{k}": getattr(human, k) for k in AdviceBuffer.FIELDS},
               **{f"counter.{k}": v for k, v in advice.counters.items()},
               "r_episode_t": advice.r_episode_t, "advice_total_t": advice.advice_total_t, "human._rows": human._rows}
    assert {k: t.device.type for k, t in tensors.items()} == {k: "meta" for k in tensors}


def test_a_runs_advice_path_is_built_on_its_device_and_a_person_logs_into_its_folder(tmp_path, monkeypatch):
    meta = torch.device("meta")
    config = make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (0, 1), **TINY})
    streams = training_streams(config.seeds, 1, 4, config.rng_chunk, meta)
    advice = Advice.for_run(config, get_card("pendulum"), 3, 1, 8, streams, None, meta)
    assert isinstance(advice.advisor, PolicyAdvisor)  # the shipped expert, moved to the run's device
    assert {p.device.type for p in advice.advisor.actor.parameters()} == {"meta"}
    assert advice.b_h.obs.device.type == "meta" and advice.rule.queue.device.type == "meta"
    assert advice.counters["asked"].device.type == "meta" and advice.r_episode_t.device.type == "meta"
    phrl = make_config({"task": "pendulum", "method": "phrl", "seeds": (0, 1), **TINY})
    assert Advice.for_run(phrl, get_card("pendulum"), 3, 1, 8, streams, None, meta).b_h is None  # no B_h: no A loss

    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")  # a person's window without a screen
    person = make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (3,), **TINY, "advice.advisor": "human"})
    streams = training_streams(person.seeds, 1, 4, person.rng_chunk, CPU)
    def frame():
        return None

    advice = Advice.for_run(person, get_card("pendulum"), 3, 1, 8, streams, None, CPU, tmp_path, frame)
    assert advice.advisor.log.path == tmp_path / "advice_log.csv"  # the run's folder, beside its episodes.csv
    assert advice.advisor.screen.frame is frame  # the env's picture, for the window


def test_end_episodes_folds_only_the_finished_seeds_by_hand():
    config = dataclasses.replace(AdviceConfig(), return_average="last")
    delayed = Delay(Echo(), 2, 2, 1, CPU)
    advice = Advice(config, 0.0, 2, None, delayed, None, CPU)
    delayed(torch.zeros(2, 1), AGENT, ASK, 1)  # both seeds one step into their episodes
    counts = {"advised": np.array([3, 4]), "asked": np.array([5, 6])}
    advice.end_episodes([0], counts, np.array([10.0, 99.0]))
    advice.end_episodes([0], counts, np.array([20.0, 99.0]))
    assert advice.queries_total.tolist() == [10, 0] and advice.advice_total.tolist() == [6, 0]  # summed, seed 0 only
    assert advice.r_episode[0] == 20.0 and np.isnan(advice.r_episode[1])  # `last`: the latest return, not an EMA
    assert delayed.age.tolist() == [0, 1]  # the advisor ends seed 0's episode only
    assert advice.advice_total_t.tolist() == [6.0, 0.0]  # the device copy follows
    # R_episode meets I_R in float32 (docs/deviations.md), as does the advice total the cap reads
    assert advice.r_episode_t.dtype == torch.float32 and advice.advice_total_t.dtype == torch.float32


def test_the_advisor_chain_is_said_in_words():
    from qdp.engine.advice.advisors import describe_advisor

    plain = make_config({"method": "qdp-hrl"}).advice
    assert describe_advisor(plain, "experts/pendulum/expert.pt") == \
        "expert (experts/pendulum/expert.pt); its answers as given"
    noisy = make_config({"method": "qdp-hrl", "advice.advisor_delay": 3, "advice.advisor_abstain": 0.2}).advice
    assert describe_advisor(noisy) == "expert; answers 3 steps late (abstains in an episode's first 3), " \
        "abstains with probability 0.2"
    noisy = make_config({"method": "qdp-hrl", "advice.advisor_noise": 0.1, "advice.advisor_epsilon": 0.05}).advice
    assert describe_advisor(noisy) == \
        "expert; Gaussian noise sigma 0.1, a uniformly random action with probability 0.05"


def test_a_noise_model_calls_an_older_advisors_one_argument_episode_hook():
    class Older(Advisor):  # written before end_episodes took the episodes' returns
        def __init__(self):
            self.ended = []

        def __call__(self, obs, agent, ask, step):
            return torch.zeros(obs.shape[0], 1), torch.ones(obs.shape[0], dtype=torch.bool)

        def end_episodes(self, done):
            self.ended.append(done)

    older = Older()
    GaussianNoise(older, 0.1, Scripted([[0.0], [0.0]])).end_episodes([1])
    assert older.ended == [[1]]
