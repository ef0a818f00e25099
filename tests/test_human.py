"""A real person as the advisor, tested without one (issue 17): pygame's dummy video driver, and a scripted
"person" thread that answers each prompt by posting gamepad events (the expert's action after a fixed delay),
exactly as a stick and a button would. Also replay, clone, the delay model and the bad inputs."""

import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch

from conftest import TINY
from qdp.config import make_config
from qdp.engine.advice import person_words
from qdp.engine.advice.log import ReplayDiverged, fit_clone, read_advice_log
from qdp.engine.policy_io import load_policy
from qdp.engine.train import Trainer
from qdp.errors import ConfigError
from qdp.runfiles import ADVICE_LOG
from qdp.tasks import get_card
from scripted_person import ScriptedPerson

ROOT = Path(__file__).resolve().parent.parent
EXPERT = ROOT / "experts" / "pendulum" / "expert.pt"
STEPS = 800  # 4 Pendulum episodes: the rule asks from the first steps (R_episode < I_R)
DELAY = 0.01


@pytest.fixture
def display(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.delenv("DISPLAY", raising=False)


UNPACED = {"advice.human_per_minute": 0, "advice.human_min_gap": 0, "advice.human_break": 0.0,
           "advice.human_fps": 5000.0}
"""Every prompt of the gate shown, the env as fast as it goes: the tests of the mechanics (pacing has its own)."""


def human_config(**extra):
    return make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (3,), "total_steps": STEPS, **TINY,
                        "advice.advisor": "human", "advice.human_timeout": 5.0, **UNPACED, **extra})


def run_with_person(out: Path, config, answer: bool = True) -> Trainer:
    trainer = Trainer(config, get_card("pendulum"), out)
    ScriptedPerson(trainer, load_policy(EXPERT, "pendulum", 3, 1), DELAY, answer).train()
    return trainer


@pytest.fixture(scope="module")
def human_run(tmp_path_factory):
    import os

    os.environ["SDL_VIDEODRIVER"] = "dummy"
    out = tmp_path_factory.mktemp("human") / "run"
    trainer = run_with_person(out, human_config())
    return out, trainer


def test_a_scripted_person_advises_and_every_prompt_is_logged(human_run):
    out, trainer = human_run
    episodes = pd.read_csv(out / "seed3" / "episodes.csv")
    log = read_advice_log(out / "seed3" / ADVICE_LOG, 3, 1)
    assert len(log["step"]) == episodes["queries"].sum() > 0  # one row per prompt
    assert log["answered"].all() and set(log["how"]) == {"answer"}
    assert (log["latency_s"] >= DELAY - 1e-3).all() and (log["latency_s"] < 5.0).all()
    expert = load_policy(EXPERT, "pendulum", 3, 1)
    with torch.no_grad():
        wanted = expert(torch.from_numpy(log["obs"]).unsqueeze(0)).squeeze(0).numpy()
    # the stick carried the expert's action; within the stick's dead zone it reads as the rest value (0)
    from qdp.engine.advice.controls import DEADZONE

    wanted = np.where(np.abs(wanted) > DEADZONE, np.clip(wanted, -1, 1), 0.0)
    np.testing.assert_allclose(log["advice"], wanted, atol=1e-6)
    # advice reached B_h: every advised step (the gap rule is off) is an answered prompt
    assert episodes["advice"].sum() == len(log["step"]) == int(trainer.b_h.size[0])


def test_the_replay_of_a_persons_log_reproduces_the_run_bit_for_bit(human_run, tmp_path):
    out, _ = human_run
    _replays_bit_for_bit(out, human_config(), tmp_path)


def test_only_a_persons_run_and_its_replay_render_the_env(human_run, tmp_path):
    """Rendering costs time at every step and adds particles to LunarLander's world: a run renders its envs exactly
    where a person sees them (the human advisor) or where its replay must step the same world (replay)."""
    out, trainer = human_run
    replay = Trainer(human_config(**{"advice.advisor": "replay", "advice.advice_log": str(out / "seed3" / ADVICE_LOG)}),
                     get_card("pendulum"), tmp_path / "replay")
    expert = Trainer(human_config(**{"advice.advisor": "expert"}), get_card("pendulum"), tmp_path / "expert",
                     expert=EXPERT)
    modes = [run.env_group.envs[0].render_mode for run in (trainer, replay, expert)]
    replay.close()
    expert.close()
    assert modes == ["rgb_array", "rgb_array", None]


def test_a_replay_with_another_seed_says_it_is_another_run(human_run, tmp_path):
    out, _ = human_run
    config = human_config(**{"advice.advisor": "replay", "advice.advice_log": str(out / "seed3" / ADVICE_LOG),
                             "seeds": (4,)})
    replay = Trainer(config, get_card("pendulum"), tmp_path / "replay")
    with pytest.raises(ReplayDiverged, match="observation differs|was not|did not"):
        replay.run()
    replay.close()


def test_the_clone_learns_the_persons_actions_and_advises_another_seed(human_run, tmp_path):
    out, _ = human_run
    path = out / "seed3" / ADVICE_LOG
    log = read_advice_log(path, 3, 1)
    n = len(log["step"])
    held_out = np.arange(n) % 5 == 0
    fit = tmp_path / "fit.csv"  # the same log without the held-out prompts
    lines = path.read_text().splitlines()
    fit.write_text("\n".join([lines[0]] + [line for i, line in enumerate(lines[1:]) if not held_out[i]]) + "\n")
    actor, info = fit_clone(fit, 3, 1)
    assert info["loss_last"] < 0.2 * info["loss_first"]
    with torch.no_grad():
        predicted = actor(torch.from_numpy(log["obs"][held_out]).unsqueeze(0)).squeeze(0).numpy()
    assert np.abs(predicted - log["advice"][held_out]).mean() < 0.15  # close on prompts it never saw
    config = human_config(**{"advice.advisor": "clone", "advice.advice_log": str(path), "seeds": (7, 8),
                             "total_steps": 400})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "clone")
    trainer.run()
    trainer.close()
    advised = sum(pd.read_csv(tmp_path / "clone" / f"seed{s}" / "episodes.csv")["advice"].sum() for s in (7, 8))
    assert advised > 0


def test_no_answer_in_time_abstains(display, tmp_path):
    trainer = run_with_person(tmp_path / "run", human_config(**{"advice.human_timeout": 0.02, "total_steps": 400}),
                              answer=False)
    episodes = pd.read_csv(tmp_path / "run" / "seed3" / "episodes.csv")
    log = read_advice_log(tmp_path / "run" / "seed3" / ADVICE_LOG, 3, 1)
    assert len(log["step"]) == episodes["queries"].sum() == episodes["abstained"].sum() > 0
    assert set(log["how"]) == {"timeout"} and not log["answered"].any()
    assert episodes["advice"].sum() == 0 and int(trainer.b_h.size[0]) == 0
    assert (log["latency_s"] >= 0.02).all()


def _text_rows(image: np.ndarray, top: int, bottom: int) -> int:
    """How many pixel rows of image[:, top:bottom] hold white (text) pixels."""
    return int((image[:, top:bottom] > 240).all(axis=2).any(axis=0).sum())


@pytest.mark.parametrize("scale", [1, 2])
def test_the_window_shows_banner_picture_bars_legend_and_status_without_a_dead_strip(display, tmp_path, scale):
    import pygame

    advisor, env = _advisor(tmp_path, **{"advice.human_scale": scale})
    frame = env.render()
    advisor.step, advisor.tally["answer"] = 120, 4
    advisor.screen.draw(np.array([0.3], dtype=np.float32), np.array([-0.8], dtype=np.float32), "prompt",
                        person_words.prompt_text(4.0))
    shot = tmp_path / "prompt.png"
    advisor.screen.save(shot)
    image = pygame.surfarray.array3d(pygame.image.load(str(shot)))  # (width, height, 3)
    assert image.shape[0] == frame.shape[1] * scale  # as wide as the env's picture: no dead strip
    top = advisor.screen.window.frame_top
    banner = image[:, :top]
    assert (np.abs(banner.reshape(-1, 3).astype(int) - (200, 40, 40)).sum(axis=1) < 30).mean() > 0.5  # red banner
    assert _text_rows(image, 0, top) > 0  # with white text on it
    picture = image[:, top:top + frame.shape[0] * scale]
    assert picture.std() > 5  # the env's picture
    below = top + frame.shape[0] * scale
    from qdp.engine.advice.window import AGENT, YOU
    panel = image[:, below:].reshape(-1, 3).astype(int)
    for colour in (AGENT, YOU):  # the agent's proposal and the person's action as bars
        assert (np.abs(panel - colour).sum(axis=1) < 10).sum() > 20 * scale
    line = advisor.screen.window.line
    bars_end = below + 4 * scale + (2 * line + 6 * scale)
    assert _text_rows(image, bars_end, image.shape[1]) >= 2 * line * 0.5  # legend and status lines have text
    assert "SPACE sends" in advisor.keys_text() and "LEFT: torque clockwise" in advisor.keys_text()
    assert "step 120/800" in advisor.status_text() and "answered 4" in advisor.status_text()
    assert advisor.controls.word(0, 0.0) == "off" and advisor.controls.word(0, 0.5) == "anticlockwise 0.50"
    advisor.close()
    env.close()


def test_a_person_watches_the_env_at_its_own_frame_rate_and_sees_the_runs_length(display, tmp_path):
    """Without advice.human_fps the window runs at the env's render rate (LunarLander's 50 fps, not Pendulum's 30),
    and its status line counts toward the run's total steps."""
    config = make_config({"task": "lunarlander", "method": "qdp-hrl", "seeds": (0,), "total_steps": 400, **TINY,
                          "advice.advisor": "human"})
    trainer = Trainer(config, get_card("lunarlander"), tmp_path / "run")
    person = trainer.advice.advisor
    trainer.close()
    assert (person.screen.fps, person.total_steps) == (50.0, 400)


def test_lunarlanders_rest_action_reads_off(display):
    import pygame

    from qdp.engine.advice.controls import Controls

    pygame.display.init()
    controls = Controls("lunarlander", get_card("lunarlander").human_controls, 2)
    rest, held = controls.action(set(), {})
    assert not held and [controls.word(i, v) for i, v in enumerate(rest)] == ["off", "off"]  # not "main=-1.00"
    assert controls.word(0, 0.6) == "fire 0.60" and controls.word(1, -0.8) == "left engine 0.80"
    assert controls.word(1, 0.3) == "off"  # |side| < 0.5 fires no side engine


def test_a_person_needs_one_seed_a_display_and_a_mapping(monkeypatch, tmp_path):
    with pytest.raises(ConfigError, match="advises one seed"):
        make_config({"task": "pendulum", "method": "qdp-hrl", "seeds": (0, 1), "advice.advisor": "human"})
    with pytest.raises(ConfigError, match="advice_log' is needed"):
        make_config({"task": "pendulum", "method": "qdp-hrl", "advice.advisor": "clone"})
    for name in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"):
        monkeypatch.delenv(name, raising=False)
    with pytest.raises(ConfigError, match="needs a display"):
        Trainer(human_config(), get_card("pendulum"), tmp_path / "a")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    config = make_config({"task": "walker2d", "method": "qdp-hrl", "seeds": (0,), **TINY, "advice.advisor": "human"})
    with pytest.raises(ConfigError, match="walker2d' has no human_controls"):
        Trainer(config, get_card("walker2d"), tmp_path / "b")
    missing = human_config(**{"advice.advisor": "replay", "advice.advice_log": str(tmp_path / "nope.csv")})
    with pytest.raises(ConfigError, match="nope.csv does not exist"):
        Trainer(missing, get_card("pendulum"), tmp_path / "c")
    own = tmp_path / "d" / ".partial-s3" / "seed3" / ADVICE_LOG  # the log this replay would write
    own.parent.mkdir(parents=True)
    from qdp.engine.advice.log import log_columns
    own.write_text(",".join(log_columns(3, 1)) + "\n")
    with pytest.raises(ConfigError, match="would write its own advice log over the one it replays"):
        Trainer(human_config(**{"advice.advisor": "replay", "advice.advice_log": str(own)}), get_card("pendulum"),
                tmp_path / "d")


def test_the_cost_of_a_persons_run(human_run, tmp_path):
    from qdp.study.cost import run_cost

    out, _ = human_run
    cost = run_cost(out).iloc[0]
    log = read_advice_log(out / "seed3" / ADVICE_LOG, 3, 1)
    assert cost["prompts"] == cost["answered"] == cost["advised"] == len(log["step"]) and cost["timeouts"] == 0
    assert DELAY <= cost["latency_median_s"] < 5.0
    assert 200 <= cost["watch_steps"] <= STEPS  # the gate is open in the first episode at least
    assert np.isclose(cost["watch_min_at_render_rate"], cost["watch_steps"] / 30 / 60)  # Pendulum renders at 30 fps
    assert 0 < cost["watch_min_wall"] < 10
    with pytest.raises(ConfigError, match="holds no run, finished or in progress"):
        run_cost(tmp_path)


def _advisor(tmp_path, **sets):
    from qdp.engine.advice.person import HumanAdvisor
    from qdp.tasks import make_env

    card = get_card("pendulum")
    env = make_env(card, "rgb_array")
    env.reset(seed=0)
    advisor = HumanAdvisor(card, human_config(**sets).advice, 3, 1, env.render, tmp_path, torch.device("cpu"),
                           total_steps=STEPS, render_fps=30.0)
    return advisor, env


def _post_keys(*names, after: float = 0.0):
    """Key presses, now or `after` seconds from now (a prompt drains what was pressed before it opened)."""
    import threading

    import pygame

    def post():
        for name in names:
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.key.key_code(name), mod=0, unicode=""))
    threading.Timer(after, post).start() if after else post()


def _key(kind, name: str):
    import pygame

    pygame.event.post(pygame.event.Event(kind, key=pygame.key.key_code(name), mod=0, unicode=""))


def test_keyboard_answers_accepts_declines(display, tmp_path):
    import pygame

    obs, agent, ask = torch.zeros(1, 3), torch.full((1, 1), 0.3), torch.ones(1, dtype=torch.bool)
    advisor, env = _advisor(tmp_path)
    _post_keys("right", "space", after=0.2)  # while the prompt is open: hold → (torque +1), then send
    advice, given = advisor(obs, agent, ask, 1)
    assert given.item() and advice.item() == 1.0
    _key(pygame.KEYUP, "right")
    _post_keys("a", after=0.2)  # accept the agent's proposal: not advice
    advice, given = advisor(obs, agent, ask, 2)
    assert not given.item() and advice.item() == pytest.approx(0.3)
    _post_keys("n", after=0.2)  # decline
    advice, given = advisor(obs, agent, ask, 3)
    assert not given.item()
    advice, given = advisor(obs, agent, torch.zeros(1, dtype=torch.bool), 4)  # not asked: no prompt, no row
    assert not given.item()
    log = read_advice_log(tmp_path / ADVICE_LOG, 3, 1)
    assert list(log["how"]) == ["answer", "accepted", "declined"] and list(log["step"]) == [1, 2, 3]
    assert list(log["answered"]) == [True, False, False] and not log["is_intervention"].any()
    assert advisor.prompts == 3 and "accepted 1" in advisor.status_text()
    advisor.start()  # a fresh run in the same folder (a killed attempt without checkpoint): its prompts go
    assert len(read_advice_log(tmp_path / ADVICE_LOG, 3, 1)["step"]) == 0
    advisor.close()
    env.close()


def test_take_over_is_advice_only_while_the_gate_lets_anyone(display, tmp_path):
    import pygame

    obs, agent = torch.zeros(1, 3), torch.full((1, 1), 0.3)
    yes, no = torch.ones(1, dtype=torch.bool), torch.zeros(1, dtype=torch.bool)
    advisor, env = _advisor(tmp_path, **{"advice.human_pace": "takeover"})
    assert advisor.takes_over
    advice, given = advisor(obs, agent, no, 1, may=yes)  # nothing held: the agent acts
    assert not given.item()
    advice, given = advisor(obs, agent, yes, 2, may=yes)  # the rule asks: a banner, the env runs on
    assert not given.item() and advisor.banner_until > 0
    _key(pygame.KEYDOWN, "left")  # steering without SHIFT: nothing
    assert not advisor(obs, agent, no, 3, may=yes)[1].item()
    _key(pygame.KEYDOWN, "left shift")
    advice, given = advisor(obs, agent, no, 4, may=yes)  # SHIFT + left: the person's action is the advice
    assert given.item() and advice.item() == -1.0 and advisor.banner_until == 0  # and answers the banner
    assert not advisor(obs, agent, no, 5, may=no)[1].item()  # the return gate closed: no take-over
    _key(pygame.KEYUP, "left shift")
    assert not advisor(obs, agent, no, 6, may=yes)[1].item()
    log = read_advice_log(tmp_path / ADVICE_LOG, 3, 1)
    assert list(log["how"]) == ["banner", "takeover"] and list(log["step"]) == [2, 4]
    assert list(log["is_intervention"]) == [False, True] and list(log["answered"]) == [False, True]
    advisor.close()
    env.close()


def test_an_old_pace_name_says_what_replaced_it():
    with pytest.raises(ConfigError, match="realtime was redone as `takeover`"):
        human_config(**{"advice.human_pace": "realtime"})


def test_closing_the_window_checkpoints_and_the_run_resumes(display, tmp_path):
    import pygame

    from qdp.engine.train import Interrupted

    config = human_config(**{"total_steps": 400})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run", checkpoint_every=10_000)
    person = ScriptedPerson(trainer, load_policy(EXPERT, "pendulum", 3, 1), DELAY)
    original = person.run

    def close_after_some(self=person):  # answers, then closes the window at its 20th prompt
        import threading

        def watch():
            while person.answered < 20 and not person.done.is_set():
                time.sleep(0.001)
            pygame.event.post(pygame.event.Event(pygame.QUIT))
        threading.Thread(target=watch, daemon=True).start()
        original()
    person.run = close_after_some
    person.start()
    with pytest.raises(Interrupted, match="the advice window was closed at step .*checkpoint in") as stopped:
        trainer.run()
    assert stopped.value.closed  # (the CLI says so and exits 0: the person ended the session)
    person.done.set()
    trainer.close()
    assert (tmp_path / "run" / ".partial-s3" / "state.pt").exists()
    resumed = run_with_person(tmp_path / "run", config)  # the same command again
    episodes = pd.read_csv(tmp_path / "run" / "seed3" / "episodes.csv")
    log = read_advice_log(tmp_path / "run" / "seed3" / ADVICE_LOG, 3, 1)
    how = log["how"].astype(str)
    ended = how == "window_closed"
    assert ended.sum() + (how == "closed").sum() == 1  # the session's end, written once: by the open prompt, or its own
    assert list(episodes["episode"]) == [1, 2] and (~ended).sum() == episodes["queries"].sum()
    assert (np.diff(log["step"][~ended]) > 0).all()  # rows after the checkpoint were rolled back, none repeated
    assert (np.diff(log["step"]) >= 0).all()  # the end's row at the last step acted (a prompt there shares it)
    assert resumed.step == 400


def test_a_stopped_run_ends_its_advice_log_with_the_step_it_stopped_at(display, tmp_path):
    from qdp.engine.advice.log import ReplayAdvisor
    from qdp.engine.train import Interrupted

    config = human_config(**{"total_steps": 400})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run", checkpoint_every=10_000)
    trainer.on_episode = lambda t, k, row: t._request_stop(None, None)  # Ctrl-C as the first episode ends
    person = ScriptedPerson(trainer, load_policy(EXPERT, "pendulum", 3, 1), DELAY)
    person.start()
    with pytest.raises(Interrupted, match="interrupted at step 200") as stopped:
        trainer.run()
    person.done.set()
    trainer.close()
    assert not stopped.value.closed
    log = read_advice_log(tmp_path / "run" / ".partial-s3" / "seed3" / ADVICE_LOG, 3, 1)
    assert log["how"][-1] == "run_stopped" and log["step"][-1] == 200 and not log["answered"][-1]
    replay = ReplayAdvisor(tmp_path / "run" / ".partial-s3" / "seed3" / ADVICE_LOG, 3, 1, torch.device("cpu"))
    assert "run_stopped" not in replay.record["how"].tolist()  # a session's end is no prompt to replay


def _replays_bit_for_bit(out: Path, config, tmp_path: Path) -> None:
    """The replay of `out`'s advice log under `config` re-creates its logs, and its own advice log is the same."""
    replay_config = human_config(**{**{k: getattr(config.advice, k.split(".")[1]) for k in PACE_KEYS},
                                    "total_steps": config.total_steps, "advice.advisor": "replay",
                                    "advice.advice_log": str(out / "seed3" / ADVICE_LOG)})
    replay = Trainer(replay_config, get_card("pendulum"), tmp_path / "replay")
    replay.run()
    replay.close()
    for name in ("episodes.csv", "evals.csv"):  # every column but wall_time (the replay's own clock), as written
        ours, theirs = _text_without(tmp_path / "replay" / "seed3" / name), _text_without(out / "seed3" / name)
        assert ours == theirs and len(ours) > 1, name
    assert (tmp_path / "replay" / "seed3" / ADVICE_LOG).read_bytes() == (out / "seed3" / ADVICE_LOG).read_bytes()


def _text_without(path: Path, column: str = "wall_time") -> list[str]:
    """A CSV's lines as written, `column` cut out of each (its other fields byte for byte)."""
    lines = path.read_text().splitlines()
    drop = lines[0].split(",").index(column)
    return [",".join(f for i, f in enumerate(line.split(",")) if i != drop) for line in lines]


PACE_KEYS = ("advice.human_pace", "advice.human_per_minute", "advice.human_min_gap")


def test_pacing_caps_hold_in_a_run_and_what_it_suppressed_is_counted_and_replayed(display, tmp_path):
    from qdp.study.cost import run_cost

    config = human_config(**{"advice.human_per_minute": 12, "advice.human_min_gap": 25})
    run_with_person(tmp_path / "run", config)
    out = tmp_path / "run"
    episodes = pd.read_csv(out / "seed3" / "episodes.csv")
    log = read_advice_log(out / "seed3" / ADVICE_LOG, 3, 1)
    shown, paced = log["how"] == "answer", log["how"] == "paced"
    assert (shown | paced).all() and paced.sum() > shown.sum() > 0
    assert len(log["step"]) == episodes["queries"].sum()  # every prompt of the gate is a row, shown or not
    assert episodes["advice"].sum() == shown.sum() and episodes["abstained"].sum() == paced.sum()
    steps, times = log["step"][shown], log["prompt_time"][shown]
    assert (np.diff(steps) >= 25).all()  # the min gap, in env steps
    assert ((steps - 1) % 200 >= 24).all()  # and none in an episode's first 25 steps (Pendulum: 200 per episode)
    assert all(((times >= t) & (times < t + 60)).sum() <= 12 for t in times)  # the rate cap, in wall clock
    cost = run_cost(out).iloc[0]
    assert (cost["prompts"], cost["paced"], cost["answered"]) == (shown.sum(), paced.sum(), shown.sum())
    _replays_bit_for_bit(out, config, tmp_path)


def test_accepting_the_agents_proposal_is_logged_and_is_not_advice(display, tmp_path):
    config = human_config(**{"total_steps": 400})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run")
    person = ScriptedPerson(trainer, load_policy(EXPERT, "pendulum", 3, 1), DELAY, accept_every=3)
    person.train()
    log = read_advice_log(tmp_path / "run" / "seed3" / ADVICE_LOG, 3, 1)
    accepted = log["how"] == "accepted"
    assert accepted.sum() == person.accepted > 0 and (log["how"][~accepted] == "answer").all()
    np.testing.assert_array_equal(log["advice"][accepted], log["agent"][accepted])
    episodes = pd.read_csv(tmp_path / "run" / "seed3" / "episodes.csv")
    assert episodes["advice"].sum() == (~accepted).sum() == int(trainer.b_h.size[0])  # not in B_h
    _replays_bit_for_bit(tmp_path / "run", config, tmp_path)


def test_take_over_steps_are_logged_as_interventions_reach_b_h_and_replay(display, tmp_path):
    from qdp.study.cost import run_cost

    # paced too: the rule's prompts during a take-over and the suppressed ones must still be one row per step
    config = human_config(**{"advice.human_pace": "takeover", "advice.human_fps": 1000.0, "advice.human_min_gap": 15})
    trainer = Trainer(config, get_card("pendulum"), tmp_path / "run")
    person = ScriptedPerson(trainer, load_policy(EXPERT, "pendulum", 3, 1), DELAY, hold=8)
    person.train()
    out = tmp_path / "run"
    log = read_advice_log(out / "seed3" / ADVICE_LOG, 3, 1)
    took = log["how"] == "takeover"
    assert took.sum() > person.takeovers > 0 and set(log["how"][~took]) == {"banner", "paced"}
    assert (log["is_intervention"] == took).all() and (log["answered"] == took).all()
    assert (np.diff(log["step"]) > 0).all()  # one row per step at most: the replay reads them so
    episodes = pd.read_csv(out / "seed3" / "episodes.csv")
    # take-over steps are advice (the min-gap rule is off); the gate's banners alone are not
    assert episodes["advice"].sum() == took.sum() == int(trainer.b_h.size[0])
    assert episodes["queries"].sum() >= (~took).sum()
    cost = run_cost(out).iloc[0]
    assert cost["paced"] == (log["how"] == "paced").sum() > 0
    assert cost["takeover_steps"] == took.sum() and 0 < cost["takeovers"] <= cost["takeover_steps"]
    _replays_bit_for_bit(out, config, tmp_path)


def test_a_scale_that_does_not_fit_the_screen_opens_the_window_smaller_and_says_so(display, tmp_path, capsys):
    """advice.human_scale=2 on a 1600x1000 screen (issue 62): the window opens at the largest scale that fits."""
    advisor, env = _advisor(tmp_path, **{"advice.human_scale": 3})  # Pendulum's 500x500 picture: 1500 wide at 3
    advisor.screen.window.room = (1600, 1000 - 80)  # what a real 1600x1000 screen gives (the dummy driver has none)
    advisor.screen.draw(np.array([0.3], dtype=np.float32), None, "watch", "watching the agent")
    width, height = advisor.screen.window.screen.get_size()
    assert advisor.screen.window.scale == 1 and advisor.screen.window.capped and width <= 1600 and height <= 920
    assert "advice.human_scale=3 makes a window larger than this 1600x1000 screen: it opens at scale 1" in \
        capsys.readouterr().err
    roomy, _ = _advisor(tmp_path / "b", **{"advice.human_scale": 2})
    roomy.screen.window.room = (3000, 2000)
    roomy.screen.draw(np.array([0.3], dtype=np.float32), None, "watch", "watching the agent")
    assert roomy.screen.window.scale == 2 and not roomy.screen.window.capped


def test_short_episodes_roll_on_without_a_break_screen(display, tmp_path):
    """Early episodes of ~3 s would flip the banner to "episode break" every few seconds (issue 62): an episode
    shorter than STEADY_S on screen gets none; a longer one its `advice.human_break` seconds."""
    from qdp.engine.advice.person import STEADY_S

    advisor, _ = _advisor(tmp_path, **{"advice.human_break": 0.3})
    modes = []
    advisor.screen.draw = lambda agent, mine, mode, banner: modes.append(mode)
    advisor.episode_began = time.monotonic() - 0.5 * STEADY_S
    advisor.end_episodes([0], np.array([-900.0]))
    assert modes == [] and advisor.last_return == -900.0  # (the status line says the return)
    advisor.episode_began = time.monotonic() - 2 * STEADY_S
    start = time.monotonic()
    advisor.end_episodes([0], np.array([-300.0]))
    assert modes and set(modes) == {"break"} and time.monotonic() - start >= 0.3
