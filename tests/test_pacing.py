"""The pacing policy of a person (qdp.engine.advice.pacing, issue 32), by hand: a fake clock, a few steps."""

import numpy as np

from qdp.engine.advice.pacing import Pacing

OBS = np.zeros(8, dtype=np.float32)


class Clock:
    def __init__(self):
        self.now = 1000.0

    def __call__(self):
        return self.now


def test_min_gap_counts_env_steps_from_the_last_prompt_shown_and_from_the_episode_start():
    pacing = Pacing(per_minute=0, min_gap=5, clock=Clock())
    assert pacing.why_not(3, OBS) == "gap"  # an episode's first steps are a break
    assert pacing.why_not(5, OBS) is None
    pacing.show(5)
    assert [pacing.why_not(s, OBS) for s in (6, 9, 10)] == ["gap", "gap", None]
    pacing.episode_started(40)
    assert pacing.why_not(44, OBS) == "gap" and pacing.why_not(45, OBS) is None


def test_the_rate_cap_holds_in_every_minute_of_wall_clock():
    clock = Clock()
    pacing = Pacing(per_minute=3, min_gap=0, clock=clock)
    shown = []
    for step in range(1, 400):  # a prompt wanted every step, 1 s of wall clock apart
        clock.now += 1.0
        if pacing.why_not(step, OBS) is None:
            pacing.show(step)
            shown.append(clock.now)
    shown = np.array(shown)
    assert len(shown) == 3 * 7  # 399 s: the first 3 of each of the 6 full minutes and of the last part
    for t in shown:  # no 60 s window holds more than 3
        assert ((shown >= t) & (shown < t + 60)).sum() <= 3
    assert pacing.why_not(400, OBS) == "rate"


def test_quiet_states_are_not_shown_and_zero_turns_the_caps_off():
    pacing = Pacing(per_minute=0, min_gap=0, quiet=(6, 7), clock=Clock())
    landed = OBS.copy()
    landed[7] = 1.0  # a leg on the ground
    assert pacing.why_not(10, landed) == "quiet" and pacing.why_not(10, OBS) is None
    for step in range(1, 100):
        assert pacing.why_not(step, OBS) is None
        pacing.show(step)


def test_a_resumed_session_keeps_the_gap_and_starts_the_minute_afresh():
    clock = Clock()
    pacing = Pacing(per_minute=1, min_gap=10, clock=clock)
    pacing.show(50)
    resumed = Pacing(per_minute=1, min_gap=10, clock=clock)
    resumed.load_state_dict(pacing.state_dict())
    assert resumed.why_not(55, OBS) == "gap" and resumed.why_not(60, OBS) is None
    assert pacing.why_not(60, OBS) == "rate"  # the session that went on is still capped
