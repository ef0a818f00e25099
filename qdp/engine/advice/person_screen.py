"""What the advice window shows, and when (qdp.engine.advice.person): each step drawn at the person's frame rate,
and the demo's recording of it. The picture itself is qdp.engine.advice.window's; the words person_words'."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from qdp.engine.advice.window import Window


class PersonScreen:
    """A Window kept at `fps` pictures a second; `frame()` gives the env's RGB frame, `keys()` and `status()` the
    legend and the status line of the moment, `poll()` reads the person's input (qdp.engine.advice.person_input)."""

    def __init__(self, pygame, controls, frame, title: str, scale: int, fps: float, keys, status, poll):
        self.window, self.pygame, self.rest = Window(pygame, controls, title, scale), pygame, np.asarray(controls.rest)
        self.frame, self.fps, self.keys, self.status, self.poll = frame, fps, keys, status, poll
        self.last_draw = 0.0
        self.record: Path | None = None
        """When set: PNGs of the window go here (the demo recording): every `record_every`-th picture drawn
        (frame000123.png: the motion), the first picture of each prompt (prompt0001.png, ...) and the 5th step of
        each take-over (takeover00012.png)."""
        self.record_every, self.drawn = 0, 0
        self._run_step, self._run = None, 0

    def draw(self, agent: np.ndarray, mine, mode: str, banner: str) -> None:
        """Draw the env's frame now, with the agent's proposal, the person's action (None: none) and `banner`."""
        self.window.draw(np.asarray(self.frame()), agent, mine, banner, mode, self.keys(), self.status())
        self.drawn += 1
        if self.record is not None and self.record_every and self.drawn % self.record_every == 0:
            self.save(Path(self.record) / f"frame{self.drawn:06d}.png")

    def show(self, agent: np.ndarray, mine, mode: str, banner: str) -> None:
        """Draw the step as it is and keep the env at `fps` steps a second."""
        self.draw(agent, mine, mode, banner)
        wait = 1.0 / self.fps - (time.monotonic() - self.last_draw)
        if wait > 0:
            time.sleep(wait)
        self.last_draw = time.monotonic()

    def hold(self, mode: str, text: str, keep) -> float:
        """Show the rest action under `text` while `keep()`, reading the person's input every 30 ms; the seconds held
        (a pause, the break between episodes)."""
        start = time.monotonic()
        while keep():
            self.draw(self.rest, None, mode, text)
            self.pygame.time.wait(30)
            self.poll()
        return time.monotonic() - start

    def prompt_opened(self, number: int) -> None:
        """The recording's picture of prompt `number` (drawn already)."""
        if self.record is not None:
            self.save(Path(self.record) / f"prompt{number:04d}.png")

    def took_over(self, step: int, number: int) -> None:
        """A take-over step: the recording keeps the 5th step of each take-over (`number`: take-over steps so far)."""
        self._run = self._run + 1 if self._run_step == step - 1 else 1
        self._run_step = step
        if self.record is not None and self._run == 5:
            self.save(Path(self.record) / f"takeover{number:05d}.png")

    def save(self, path: Path) -> None:
        """Save the window as it is now (PNG)."""
        self.window.save(path)
