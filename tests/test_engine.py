"""The engine end to end: batched seeds equal solo seeds, determinism, every method on every task, resume."""

import json

import numpy as np
import pandas as pd
import pytest
import torch

from conftest import TINY, full_and_resumed
from qdp.config import make_config
from qdp.engine.runlog import EPISODE_COLUMNS
from qdp.engine.train import Trainer
from qdp.tasks import get_card

METHODS = ["td3", "phrl", "qdp-hrl", "qdp-subhrl"]
TASKS = ["pendulum", "lunarlander", "bipedal_hardcore", "walker2d"]


def train(tmp_path, name, task="pendulum", method="qdp-hrl", seeds=(0,), steps=600, expert=None, **sets):
    config = make_config({"task": task, "method": method, "seeds": tuple(seeds), "total_steps": steps, **TINY, **sets})
    out = tmp_path / name
    trainer = Trainer(config, get_card(task), out, expert=expert)
    trainer.run()
    trainer.close()
    return out


def test_batched_seeds_match_solo_runs(tmp_path, policy_file):
    expert = policy_file("pendulum")
    batched = train(tmp_path, "batched", seeds=(0, 1, 2), expert=expert)
    solo = train(tmp_path, "solo", seeds=(1,), expert=expert)
    a = pd.read_csv(batched / "seed1" / "episodes.csv")
    b = pd.read_csv(solo / "seed1" / "episodes.csv")
    assert len(a) == len(b) == 3
    cols = ["return", "advice", "queries", "r_episode"]
    np.testing.assert_allclose(a[cols].to_numpy(float), b[cols].to_numpy(float), rtol=1e-4, atol=1e-3)
    pa = torch.load(batched / "seed1" / "final.pt")["params"]
    pb = torch.load(solo / "seed1" / "final.pt")["params"]
    for k in pa:
        torch.testing.assert_close(pa[k], pb[k], rtol=1e-3, atol=1e-4)
    # and seeds really differ from one another
    c = pd.read_csv(batched / "seed0" / "episodes.csv")
    assert not np.allclose(a["return"], c["return"])


def test_same_seed_is_byte_identical(tmp_path, policy_file):
    expert = policy_file("pendulum")
    one = train(tmp_path, "one", seeds=(4,), expert=expert)
    two = train(tmp_path, "two", seeds=(4,), expert=expert)
    drop = lambda p: pd.read_csv(p).drop(columns="wall_time")
    pd.testing.assert_frame_equal(drop(one / "seed4" / "episodes.csv"), drop(two / "seed4" / "episodes.csv"))
    # the same weights give the same file (its SHA-256 is what expert records keep)
    assert (one / "seed4" / "final.pt").read_bytes() == (two / "seed4" / "final.pt").read_bytes()


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("method", METHODS)
def test_smoke_every_method_on_every_task(tmp_path, policy_file, task, method):
    out = train(tmp_path, "run", task=task, method=method, seeds=(0, 1), steps=700, expert=policy_file(task),
                **{"td3.learning_starts_episodes": 0.1})
    for seed in (0, 1):
        episodes = pd.read_csv(out / f"seed{seed}" / "episodes.csv")
        assert list(episodes.columns) == EPISODE_COLUMNS
        # an untrained hardcore walker may neither fall nor time out (2000 steps) in 700 steps
        assert len(episodes) >= (0 if task == "bipedal_hardcore" else 1)
        assert (out / f"seed{seed}" / "final.pt").exists()
        assert len(pd.read_csv(out / f"seed{seed}" / "evals.csv")) == 1
        if method == "td3":
            assert (episodes["advice"] == 0).all()
    assert (out / "config.json").exists() and not list(out.glob(".partial*"))


def test_advice_is_given_early(tmp_path, policy_file):
    for method in ("phrl", "qdp-hrl", "qdp-subhrl"):
        out = train(tmp_path, method, method=method, seeds=(0, 1), steps=400, expert=policy_file("pendulum"))
        for seed in (0, 1):
            first = pd.read_csv(out / f"seed{seed}" / "episodes.csv").iloc[0]
            assert first["advice"] > 0 and first["queries"] >= first["advice"]


def test_gap_rule_rejects_close_advice(tmp_path, policy_file):
    out = train(tmp_path, "gap", method="phrl", steps=400, expert=policy_file("pendulum"),
                **{"advice.advice_min_gap": 2.0})  # no two actions in [-1, 1] are 2 apart on average
    episodes = pd.read_csv(out / "seed0" / "episodes.csv")
    assert episodes["advice"].sum() == 0 and episodes["rejected_gap"].sum() == episodes["queries"].sum() > 0


def test_abstaining_advisor(tmp_path, policy_file):
    out = train(tmp_path, "abstain", method="phrl", steps=400, expert=policy_file("pendulum"),
                **{"advice.advisor_abstain": 1.0})
    episodes = pd.read_csv(out / "seed0" / "episodes.csv")
    assert episodes["advice"].sum() == 0 and episodes["abstained"].sum() > 0


def test_advice_budget_caps_each_seeds_total_exactly(tmp_path, policy_file):
    # asked every step (p = 1) with a cap of 70 advice per seed: the 200-step first episode takes exactly 70,
    # later episodes none; the same run without the cap takes more (the cap is what stops it)
    expert = policy_file("pendulum")
    sets = {"advice.bernoulli_p": 1.0, "advice.return_gate": 1e9}
    capped = train(tmp_path, "capped", method="phrl", seeds=(0, 1), steps=600, expert=expert,
                   **sets, **{"advice.advice_cap": 70})
    free = train(tmp_path, "free", method="phrl", seeds=(0,), steps=600, expert=expert, **sets)
    for seed in (0, 1):
        episodes = pd.read_csv(capped / f"seed{seed}" / "episodes.csv")
        assert episodes["advice"].tolist() == [70, 0, 0]
        assert episodes["queries"].tolist() == [200, 200, 200]  # the gate still asks; the cap refuses
    assert pd.read_csv(free / "seed0" / "episodes.csv")["advice"].sum() > 70


def test_interrupt_and_resume_gives_identical_logs(tmp_path, policy_file):
    expert = policy_file("pendulum")
    full = train(tmp_path, "full", seeds=(0, 1), steps=900, expert=expert, eval_every=300)
    config = make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (0, 1), "total_steps": 900, **TINY,
                          "eval_every": 300})
    out = tmp_path / "cut"
    first = Trainer(config, get_card("pendulum"), out, expert=expert)
    first.on_episode = lambda t, k, row: setattr(t, "_stop", t.step >= 400)
    from qdp.engine.train import Interrupted

    with pytest.raises(Interrupted):
        first.run()
    first.close()
    second = Trainer(config, get_card("pendulum"), out, expert=expert)
    second.run()
    second.close()
    for seed in (0, 1):
        for name in ("episodes.csv", "evals.csv"):
            a = pd.read_csv(full / f"seed{seed}" / name).drop(columns="wall_time")
            b = pd.read_csv(out / f"seed{seed}" / name).drop(columns="wall_time")
            pd.testing.assert_frame_equal(a, b)
        # each evaluation is logged at the step it ran (the sample-efficiency curves read it)
        assert pd.read_csv(full / f"seed{seed}" / "evals.csv")["step"].tolist() == [300, 600, 900]
        # the resumed run's clock goes on from the checkpoint's
        assert pd.read_csv(out / f"seed{seed}" / "episodes.csv")["wall_time"].is_monotonic_increasing


def test_the_progress_line_names_the_run_and_episodes_log_the_wall_time_since_it_began(tmp_path, monkeypatch):
    """The progress line's label is what `qdp status` reads ("[pendulum/td3 seeds 3,4] step ..."); wall_time is the
    seconds since the run began, never more than it has run."""
    import time

    from qdp.engine import train as train_module

    made, shown = [], []

    class Recorder(train_module.Progress):
        def __init__(self, total, start, label, every_s=30.0):
            made.append((total, start, label))
            super().__init__(total, start, label, every_s)

        def update(self, step, info):
            shown.append((step, info()))  # what the line would say at this step
            super().update(step, info)

    monkeypatch.setattr(train_module, "Progress", Recorder)
    config = make_config({"task": "pendulum", "method": "td3", "seeds": (3, 4), "total_steps": 600, **TINY})
    began = time.monotonic()
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run")
    trainer.run()
    trainer.close()
    elapsed = time.monotonic() - began
    assert made == [(600, 0, "pendulum/td3 seeds 3,4")]
    assert [step for step, _ in shown] == list(range(1, 601)) and shown[-1][1].startswith("R_ep ")
    wall = pd.read_csv(tmp_path / "run" / "seed3" / "episodes.csv")["wall_time"]
    assert (wall >= 0).all() and (wall <= elapsed).all() and wall.is_monotonic_increasing


def test_a_sigterm_checkpoints_and_stops_the_run_at_the_next_step(tmp_path):
    import signal

    from qdp.engine.train import Interrupted

    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0,), "total_steps": 900, **TINY})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run")
    trainer.on_episode = lambda t, k, row: signal.raise_signal(signal.SIGTERM)  # as `kill` would, mid-run
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(Interrupted, match="interrupted at step 200; checkpoint in"):
        trainer.run()
    trainer.close()
    assert signal.getsignal(signal.SIGTERM) is before and any(trainer.partial.iterdir())


def test_a_hardcore_run_resumes_to_the_uninterrupted_runs_logs(tmp_path):
    # BipedalWalker's Box2D world carried its history across episodes, so replaying the current episode on a new
    # env missed and later episodes drifted (the study's hardcore checkpoints would not resume); FreshWorld gives
    # every episode a new world. 100-step episodes: enough of them for the history to matter (tests/test_wrappers.py)
    import dataclasses

    card = dataclasses.replace(get_card("bipedal_hardcore"), max_episode_steps=100)
    config = make_config({"task": "bipedal_hardcore", "method": "td3", "seeds": (0,), "total_steps": 1200, **TINY})
    full, cut = full_and_resumed(tmp_path, config, card, stop=700)
    a = pd.read_csv(full / "seed0" / "episodes.csv").drop(columns="wall_time")
    b = pd.read_csv(cut / "seed0" / "episodes.csv").drop(columns="wall_time")
    assert len(a) >= 12
    pd.testing.assert_frame_equal(a, b)


def test_resume_accepts_other_execution_keys_and_names_other_differences(tmp_path):
    from qdp.engine.train import Interrupted
    from qdp.errors import ConfigError

    base = {"task": "pendulum", "method": "td3", "seeds": (0,), "total_steps": 600, **TINY}
    out = tmp_path / "run"
    first = Trainer(make_config(base), get_card("pendulum"), out)
    first.on_episode = lambda t, k, row: setattr(t, "_stop", True)
    with pytest.raises(Interrupted):
        first.run()
    first.close()
    with pytest.raises(ConfigError, match=r"differs in: td3\.gamma\)"):
        Trainer(make_config(base | {"td3.gamma": 0.9}), get_card("pendulum"), out).prepare()
    resumed = Trainer(make_config(base | {"threads": 1}), get_card("pendulum"), out)
    resumed.prepare()  # threads changes the speed only
    assert resumed.step == 200
    resumed.close()


def test_resume_refuses_logs_shorter_than_the_checkpoint_and_never_pads(tmp_path):
    from qdp.engine.train import Interrupted
    from qdp.errors import ConfigError

    base = {"task": "pendulum", "method": "td3", "seeds": (0,), "total_steps": 1000, **TINY}
    out = tmp_path / "run"
    first = Trainer(make_config(base), get_card("pendulum"), out)
    stops = iter([False, False, True])  # stop (and checkpoint) after the third episode
    first.on_episode = lambda t, k, row: setattr(t, "_stop", next(stops))
    with pytest.raises(Interrupted):
        first.run()
    first.close()
    log = out / ".partial-s0" / "seed0" / "episodes.csv"
    lines = log.read_bytes().splitlines(keepends=True)
    assert len(lines) == 4  # header + 3 episodes
    log.write_bytes(b"".join(lines[:2]))  # rows lost after the checkpoint was written
    with pytest.raises(ConfigError, match=r"records more log rows than .*episodes\.csv \(\d+ < \d+ bytes\)"):
        Trainer(make_config(base), get_card("pendulum"), out).prepare()
    assert log.read_bytes() == b"".join(lines[:2])  # unchanged: no NUL padding, nothing truncated


def test_non_finite_observation_stops_the_run_naming_seed_and_step(tmp_path, policy_file):
    import gymnasium as gym

    from qdp.engine.health import NonFinite

    class Poison(gym.Wrapper):
        def step(self, action):
            obs, r, term, trunc, info = self.env.step(action)
            self.count = getattr(self, "count", 0) + 1
            return (obs * np.nan if self.count == 123 else obs), r, term, trunc, info

    config = make_config({"task": "pendulum", "method": "td3", "seeds": (5, 6), "total_steps": 300, **TINY})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "nan")
    trainer.envs[1] = Poison(trainer.envs[1])
    with pytest.raises(NonFinite, match=r"seed\(s\) \[6\], step 123: non-finite observation"):
        trainer.run()


def test_two_processes_cannot_train_into_one_folder(tmp_path):
    import fcntl

    from qdp.errors import ConfigError

    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0,), "total_steps": 300, **TINY})
    partial = tmp_path / "run" / ".partial-s0"
    partial.mkdir(parents=True)
    with open(partial / "lock", "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        trainer = Trainer(config, get_card("pendulum"), tmp_path / "run")
        with pytest.raises(ConfigError, match="another process is training into"):
            trainer.run()


def test_non_finite_loss_stops_the_run_naming_the_quantity(tmp_path):
    from qdp.engine.health import NonFinite

    config = make_config({"task": "pendulum", "method": "td3", "seeds": (3, 4), "total_steps": 600, **TINY})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "nan")
    trainer.prepare()
    for _ in range(150):  # updates start at step 50
        trainer.step_once()
    trainer.learner.td_loss = torch.tensor([0.5, float("nan")])  # as if seed 4's last update diverged
    with pytest.raises(NonFinite, match=r"seed 4, step 150: critic TD loss is nan; the last good checkpoint is in "
                                         r".*\.partial"):
        trainer.end_episodes([0, 1], 0.4, 1.0)


def test_a_non_finite_action_stops_the_run_naming_the_seed_the_step_and_the_checkpoint(tmp_path):
    from qdp.engine.health import NonFinite

    config = make_config({"task": "pendulum", "method": "td3", "seeds": (3, 4), "total_steps": 600, **TINY})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "nan")
    trainer.prepare()
    for _ in range(5):
        trainer.step_once()
    act = trainer.act
    trainer.act = lambda obs, sigma: act(obs, sigma) * torch.tensor([[1.0], [float("nan")]])  # seed 4's actor diverged
    with pytest.raises(NonFinite, match=r"seed\(s\) \[4\], step 6: non-finite action .* checkpoint is in .*\.partial"):
        trainer.step_once()
    trainer.close()


def test_checkpoints_come_every_checkpoint_every_steps_after_a_parameter_check(tmp_path, monkeypatch):
    """A run checkpoints at each multiple of checkpoint_every before its end (the end publishes the run instead), each
    after checking the networks; a diverged network stops it naming the seed, the step and the checkpoint."""
    from qdp.engine import health
    from qdp.engine.health import NonFinite

    config = make_config({"task": "pendulum", "method": "td3", "seeds": (3, 4), "total_steps": 600, **TINY})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run", checkpoint_every=200)
    saved, checked = [], []
    save = trainer.save_checkpoint
    trainer.save_checkpoint = lambda: (saved.append(trainer.step), save())
    check = health.check_parameters
    monkeypatch.setattr(health, "check_parameters",
                        lambda learner, seeds, step, partial: (checked.append((seeds, step, partial)),
                                                               check(learner, seeds, step, partial)))
    trainer.run()
    trainer.close()
    assert saved == [200, 400]
    assert checked == [((3, 4), 200, trainer.partial), ((3, 4), 400, trainer.partial), ((3, 4), 600, trainer.partial)]
    broken = Trainer(config, get_card("pendulum"), tmp_path / "broken", checkpoint_every=200)
    broken.prepare()
    with torch.no_grad():
        next(broken.learner.critic.parameters())[2].fill_(float("nan"))  # critic group 2: seed 4's first critic
    with pytest.raises(NonFinite, match=r"seed\(s\) \[4\], step 0: non-finite critic parameters; the last good "
                                         r"checkpoint is in .*\.partial"):
        health.check_parameters(broken.learner, config.seeds, broken.step, broken.partial)
    broken.close()


def test_the_episode_hook_gets_each_seeds_logged_rows(tmp_path):
    """on_episode(trainer, k, row) (the pretrainer's target watcher): k is the seed's place, row its logged row."""
    config = make_config({"task": "pendulum", "method": "td3", "seeds": (3, 4), "total_steps": 600, **TINY})
    seen = []
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "hook",
                      on_episode=lambda t, k, row: seen.append((k, row["episode"], row["return"])))
    trainer.run()
    trainer.close()
    for k, seed in enumerate((3, 4)):
        logged = pd.read_csv(tmp_path / "hook" / f"seed{seed}" / "episodes.csv")
        hooked = [(episode, ret) for place, episode, ret in seen if place == k]
        assert [e for e, _ in hooked] == logged["episode"].tolist() == [1, 2, 3]
        assert [r for _, r in hooked] == pytest.approx(logged["return"].tolist())


def test_diverged_networks_are_named_not_blamed_on_the_env(tmp_path):
    from qdp.engine.health import NonFinite

    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0,), "total_steps": 2000, **TINY,
                          "td3.actor_lr": 1e30, "td3.critic_lr": 1e30})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "diverge")
    with pytest.raises(NonFinite) as err:
        trainer.run()
    trainer.close()
    assert "from the env" not in str(err.value)
    assert any(word in str(err.value) for word in ("actor", "critic", "TD loss")), str(err.value)


def test_a_run_completed_meanwhile_is_not_trained_again(tmp_path):
    from qdp.engine.rundir import AlreadyComplete

    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0,), "total_steps": 300, **TINY})
    out = tmp_path / "run"
    late = Trainer(config, get_card("pendulum"), out, skip_if_complete=True)  # checked "not complete" before
    first = Trainer(config, get_card("pendulum"), out)
    first.run()
    first.close()
    published = (out / "seed0" / "episodes.csv").read_bytes()
    with pytest.raises(AlreadyComplete):
        late.run()
    late.close()
    assert (out / "seed0" / "episodes.csv").read_bytes() == published


def test_exploration_sigma_decay_and_learning_start_by_hand(tmp_path):
    config = make_config({"task": "pendulum", "method": "td3", "seeds": (0,), "total_steps": 300, **TINY,
                          "td3.exploration_sigma": 0.4, "td3.exploration_decay": 0.5,
                          "td3.exploration_decay_every": 100, "td3.learning_starts_episodes": 0.5})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run")
    # sigma = 0.4 * 0.5^(step // 100): 0.4 up to step 99, 0.2 from 100, 0.1 from 200
    assert [trainer.sigma(s) for s in (0, 99, 100, 199, 200, 250)] == [0.4, 0.4, 0.2, 0.2, 0.1, 0.1]
    assert trainer.learning_starts == 100  # 0.5 x Pendulum's 200-step episodes
    trainer.prepare()
    updates = []
    for _ in range(102):
        trainer.step_once()
        updates.append(trainer.learner.updates)
    trainer.close()
    # the first update follows the env step that brings the step count to 100
    assert updates[98] == 0 and updates[99] == 1 and updates[101] == 3


def test_return_gate_closes_once_r_episode_passes_it_and_stays_open_below(tmp_path, policy_file):
    # an untrained Pendulum policy returns about -1000 to -1600 an episode: R_episode passes I_R = -1e5 after
    # the first episode (the gate is open before any), and never passes I_R = 1e9
    expert = policy_file("pendulum")
    for method in ("phrl", "qdp-hrl"):
        sets = {"advice.bernoulli_p": 1.0}
        closed = pd.read_csv(train(tmp_path, f"{method}-closed", method=method, steps=800, expert=expert,
                                   **sets, **{"advice.return_gate": -1e5}) / "seed0" / "episodes.csv")
        assert closed["queries"].iloc[0] > 0 and (closed["queries"].iloc[1:] == 0).all(), method
        assert (closed["advice"].iloc[1:] == 0).all() and (closed["r_episode"] > -1e5).all()
        open_ = pd.read_csv(train(tmp_path, f"{method}-open", method=method, steps=800, expert=expert,
                                  **sets, **{"advice.return_gate": 1e9}) / "seed0" / "episodes.csv")
        assert (open_["queries"] > 0).all(), method


def test_advice_buffer_holds_exactly_the_advice_used(tmp_path, policy_file):
    config = make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (0, 1), "total_steps": 600, **TINY,
                          "advice.advisor_abstain": 0.3, "advice.advice_min_gap": 0.3,
                          "advice.return_gate": 1e9})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run", expert=policy_file("pendulum"))
    trainer.run()
    trainer.close()
    for k, seed in enumerate((0, 1)):
        episodes = pd.read_csv(tmp_path / "run" / f"seed{seed}" / "episodes.csv")
        used = int(episodes["advice"].sum())
        assert int(trainer.b_h.size[k]) == used > 0
        assert episodes["queries"].sum() > used  # abstained and too-close answers were asked but not stored
        assert episodes["abstained"].sum() > 0 and episodes["rejected_gap"].sum() > 0


def test_phrl_asks_at_rate_p(tmp_path, policy_file):
    out = train(tmp_path, "rate", method="phrl", seeds=(0, 1), steps=1000, expert=policy_file("pendulum"),
                **{"advice.bernoulli_p": 0.3, "advice.return_gate": 1e9})
    for seed in (0, 1):
        rate = pd.read_csv(out / f"seed{seed}" / "episodes.csv")["queries"].sum() / 1000
        assert abs(rate - 0.3) < 0.05  # binomial sd 0.0145: more than 3 sd


@pytest.mark.parametrize("method, name", [("phrl", "expert.pt"), ("qdp-hrl", "expert.pt"),
                                          ("qdp-subhrl", "subexpert.pt")])
def test_each_method_reads_its_named_advisor_file(tmp_path, method, name):
    from qdp.files import file_sha256

    config = make_config({"task": "pendulum", "method": method, "seeds": (0,), "total_steps": 5, **TINY})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / method)
    trainer.run()
    trainer.close()
    assert trainer.expert_path.name == name and trainer.expert_path.parent.name == "pendulum"
    record = json.loads((tmp_path / method / "config.json").read_text())
    assert record["expert_sha256"] == file_sha256(trainer.expert_path)


def test_queue_prefill_and_absolute_disagreement_reach_the_gate(tmp_path, policy_file, monkeypatch):
    from qdp.engine.advice import gates

    flags = []
    real = gates.disagreement
    monkeypatch.setattr(gates, "disagreement", lambda q, absolute=False: flags.append(absolute) or real(q, absolute))
    config = make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (0, 1), "total_steps": 5, **TINY,
                          "advice.queue_prefill": 10, "advice.disagreement_abs": True})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "q", expert=policy_file("pendulum"))
    queue = trainer.advice.rule.queue.clone()
    trainer.run()
    trainer.close()
    assert torch.equal(queue, gates.empty_queue(2, 15, 10))  # 5 slots of -inf, then 10 zeros
    assert flags == [True] * 5


def test_evaluation_scores_the_raw_return_and_success_on_it():
    """Evaluator.run sums the env's own reward (info["reward_raw"]) into return_raw and the shaped one into return, and
    eval_rows reads both score and success from the raw one (on the hardcore walker they differ: a fall is -100 raw,
    -1 shaped)."""
    import gymnasium as gym

    from qdp.engine.evaluate import Evaluator, eval_rows
    from qdp.engine.networks import Actor

    class Shaped(gym.Env):  # 3 steps; shaped reward 1, the env's own 10 (what RawReward records)
        observation_space = gym.spaces.Box(-1, 1, (1,))
        action_space = gym.spaces.Box(-1, 1, (1,))

        def reset(self, seed=None, options=None):
            self.t = 0
            return np.zeros(1, dtype=np.float32), {}

        def step(self, action):
            self.t += 1
            return np.zeros(1, dtype=np.float32), 1.0, self.t == 3, False, {"reward_raw": 10.0}

    evaluator = Evaluator(get_card("pendulum"), 2, torch.device("cpu"))
    evaluator.close()
    evaluator.envs = [Shaped(), Shaped()]
    actor = Actor(1, 1, 4, [torch.Generator().manual_seed(s) for s in (0, 1)])
    result = evaluator.run(actor, np.zeros((2, 2), dtype=np.int64))
    assert (result["return"] == 3.0).all() and (result["return_raw"] == 30.0).all() and (result["length"] == 3).all()
    rows = eval_rows(result, step=7, success_threshold=20.0, wall=0.0)
    assert [(r["return_mean"], r["return_raw_mean"], r["success_rate"]) for r in rows] == [(3.0, 30.0, 1.0)] * 2
    # success is strictly above the threshold (a raw 30 at a threshold of 30 is not one); wall time in ms
    rows = eval_rows(result, step=7, success_threshold=30.0, wall=1.23456)
    assert [(r["step"], r["success_rate"], r["wall_time"]) for r in rows] == [(7, 0.0, 1.235)] * 2


def test_evaluation_feeds_float64_observations_to_a_float32_actor():
    """MuJoCo's Walker2d observes in float64; the actor's weights are float32: the evaluator casts (2 steps)."""
    import gymnasium as gym

    from qdp.engine.evaluate import Evaluator
    from qdp.engine.networks import Actor

    class Float64(gym.Env):
        observation_space = gym.spaces.Box(-1, 1, (3,), dtype=np.float64)
        action_space = gym.spaces.Box(-1, 1, (1,))

        def reset(self, seed=None, options=None):
            self.t = 0
            return np.full(3, 0.5), {}

        def step(self, action):
            self.t += 1
            return np.full(3, 0.5), 1.0, self.t == 2, False, {"reward_raw": 1.0}

    evaluator = Evaluator(get_card("pendulum"), 2, torch.device("cpu"))
    evaluator.close()
    evaluator.envs = [Float64(), Float64()]
    actor = Actor(3, 1, 4, [torch.Generator().manual_seed(s) for s in (0, 1)])
    result = evaluator.run(actor, np.zeros((2, 1), dtype=np.int64))
    assert (result["length"] == 2).all() and (result["return_raw"] == 2.0).all()
    # a one-group actor (an expert) plays every env at once: its one weight set over the envs as its batch
    expert = Actor(3, 1, 4, [torch.Generator().manual_seed(0)])
    evaluator.envs = [Float64(), Float64()]
    assert (evaluator.run(expert, np.zeros((2, 1), dtype=np.int64))["length"] == 2).all()


def test_the_random_policy_acts_uniformly_in_the_action_box_from_consecutive_reset_seeds(monkeypatch):
    """random_policy_return on a recording env (10 steps an episode, shaped reward 1, the env's own 10): reset seeds
    seed, seed + 1, ...; float32 actions uniform in [-1, 1]; each episode's return summed from 0."""
    import gymnasium as gym

    from qdp.engine import evaluate

    class Recording(gym.Env):
        observation_space = gym.spaces.Box(-1, 1, (1,))
        action_space = gym.spaces.Box(-1, 1, (2,))
        seeds, actions, closed = [], [], False

        def reset(self, seed=None, options=None):
            self.seeds.append(seed)
            self.t = 0
            return np.zeros(1, dtype=np.float32), {}

        def step(self, action):
            self.actions.append(action)
            self.t += 1
            return np.zeros(1, dtype=np.float32), 1.0, self.t == 10, False, {"reward_raw": 10.0}

        def close(self):
            self.closed = True

    env = Recording()
    monkeypatch.setattr(evaluate, "make_env", lambda card: env)
    assert evaluate.random_policy_return(get_card("pendulum"), episodes=3, seed=7) == (100.0, 0.0)
    assert env.seeds == [7, 8, 9] and env.closed
    actions = np.stack(env.actions)
    assert actions.dtype == np.float32 and actions.shape == (30, 2)
    assert actions.min() >= -1 and actions.max() <= 1 and actions.min() < -0.8 and actions.max() > 0.8
    assert evaluate.random_policy_return(get_card("pendulum"), episodes=1, seed=7, reward="shaped") == (10.0, 0.0)


def test_the_random_policys_return_is_the_envs_own_or_the_shaped_one():
    """The normalisation's random-policy return (expert records, scores): on the hardcore walker with reset seeds 13
    and 14 (actions drawn from seed 13) both random episodes fall within ~100 steps: -100 in the env's reward, -1 in
    the training reward, the rest alike."""
    from qdp.engine.evaluate import eval_reset_seeds, random_policy_return
    from qdp.runfiles import RECORD_EVAL_SEED

    card = get_card("bipedal_hardcore")
    raw_mean, raw_std = random_policy_return(card, episodes=2, seed=13)
    shaped_mean, shaped_std = random_policy_return(card, episodes=2, seed=13, reward="shaped")
    assert raw_mean - shaped_mean == pytest.approx(-99.0, abs=1e-3) and raw_std == pytest.approx(shaped_std, abs=1e-4)
    assert raw_std > 0.5  # the std over two different episodes, not over one
    assert random_policy_return(card, episodes=1, seed=13)[0] != pytest.approx(raw_mean)
    assert random_policy_return(card, episodes=2, seed=12)[0] != pytest.approx(raw_mean)
    # the records' defaults: 20 episodes from reset seed RECORD_EVAL_SEED
    pendulum = get_card("pendulum")
    assert RECORD_EVAL_SEED == 100_000
    assert random_policy_return(pendulum) == random_policy_return(pendulum, episodes=20, seed=100_000, reward="raw")
    np.testing.assert_array_equal(eval_reset_seeds(7, 3), [[7, 8, 9]])
    np.testing.assert_array_equal(eval_reset_seeds(7, 2, rows=2), [[7, 8], [7, 8]])
    assert eval_reset_seeds(7, 2).dtype == np.int64
