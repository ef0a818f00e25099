"""Which of the query rule's prompts a person is shown: the pacing policy of a human advisor (issue 32).

The gate (qdp.engine.advice.rules) asks on ~7% of LunarLander's steps, a median 7 steps apart: shown as they come,
that is ~35 prompts a minute for a quick person, an hour of answering without a break. A person is shown a prompt
only when all of these hold (each a key; 0 turns it off):

- `advice.human_min_gap` env steps have passed since the last prompt shown, and since the episode began (an
  episode's first steps are the break between episodes);
- fewer than `advice.human_per_minute` prompts were shown in the last 60 s of wall-clock time;
- the state is not one the card marks quiet (`human_quiet`: LunarLander with a leg on the ground: landing, landed
  or crashed, too late for a person to see and correct).

A suppressed prompt is not advice (the advisor abstains there) and goes to the advice log as `paced`, so the
cost table counts it and a replay re-creates the session bit for bit although the rate cap reads the wall clock.
This is part of the method's behaviour with a person: docs/deviations.md.
"""

from __future__ import annotations

import collections
import time

import numpy as np

WINDOW_S = 60.0
"""The rate cap counts the prompts shown in this many seconds of wall-clock time."""


class Pacing:
    """The pacing policy of one person (one seed). `clock` gives seconds (wall clock; tests pass their own)."""

    def __init__(self, per_minute: float, min_gap: int, quiet: tuple[int, ...] = (), clock=time.monotonic):
        self.per_minute, self.min_gap, self.quiet, self.clock = per_minute, min_gap, tuple(quiet), clock
        self.last_step = 0
        """The env step of the last prompt shown, or of the current episode's start (1-based steps; 0: none)."""
        self.shown = collections.deque()
        """Wall-clock times of the prompts shown in the last WINDOW_S seconds."""

    def why_not(self, step: int, obs: np.ndarray) -> str | None:
        """None if a prompt at env step `step` (1-based) in state `obs` may be shown now, else why not: `gap`,
        `rate` or `quiet`."""
        if any(obs[i] > 0.5 for i in self.quiet):
            return "quiet"
        if self.min_gap and step - self.last_step < self.min_gap:
            return "gap"
        now = self.clock()
        while self.shown and now - self.shown[0] >= WINDOW_S:
            self.shown.popleft()
        if self.per_minute and len(self.shown) >= self.per_minute:
            return "rate"
        return None

    def show(self, step: int) -> None:
        """A prompt at `step` is shown to the person."""
        self.last_step = step
        self.shown.append(self.clock())

    def episode_started(self, step: int) -> None:
        """A new episode begins after env step `step`: its first `min_gap` steps are a break."""
        self.last_step = step

    def state_dict(self) -> dict:
        return {"last_step": self.last_step}  # the wall-clock window starts afresh in a resumed session

    def load_state_dict(self, state: dict) -> None:
        self.last_step = int(state.get("last_step", 0))
