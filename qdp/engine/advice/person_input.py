"""What a person at the advice window does: keys held, stick positions, the pause key, a closed window. Read from
pygame's event queue only (key, button and stick events), so a scripted person that posts events drives it exactly
as a keyboard does (qdp.engine.advice.person)."""

from __future__ import annotations

import signal

import numpy as np

from qdp.engine.advice.controls import PAUSE, TAKEOVER, Controls


class PersonInput:
    """The input side of the window: `events()` drains the queue each step; `held` (key codes), `sticks` (axis ->
    position), `paused` (P toggles it) and `stop` ("closed" once the window is closed, "stopped" on Ctrl-C) follow
    it."""

    def __init__(self, pygame, controls: Controls):
        self.pygame, self.controls = pygame, controls
        self.held, self.sticks, self.paused, self.stop = set(), {}, False, False

    def events(self) -> list:
        """Drain the queue, tracking held keys and stick positions and the pause key; a closed window stops the
        run (as SIGINT: the trainer checkpoints and stops, as on Ctrl-C). Returns the events drained."""
        pg, events = self.pygame, self.pygame.event.get()
        for event in events:
            if event.type == pg.KEYDOWN:
                self.held.add(event.key)
                if event.key in self.codes(PAUSE):
                    self.paused = not self.paused
            elif event.type == pg.KEYUP:
                self.held.discard(event.key)
            elif event.type == pg.JOYAXISMOTION:
                self.sticks[event.axis] = float(event.value)
            elif event.type == pg.QUIT and not self.stop:
                self.stop = "closed"
                signal.raise_signal(signal.SIGINT)
        return events

    def codes(self, keys: tuple[str, ...]) -> set[int]:
        """pygame's key codes of the named keys."""
        return {self.pygame.key.key_code(k) for k in keys}

    def pressed(self, event, keys: tuple[str, ...], button: int) -> bool:
        """Is `event` a press of one of `keys` or of gamepad `button`?"""
        pg = self.pygame
        return ((event.type == pg.KEYDOWN and event.key in self.codes(keys))
                or (event.type == pg.JOYBUTTONDOWN and event.button == button))

    def action(self) -> np.ndarray:
        """The action the person holds now (keys and sticks; nothing held: the card's rest action)."""
        return self.controls.action(self.held, self.sticks)[0]

    def taking_over(self) -> bool:
        """Is the person steering (SHIFT held, or a stick past the dead zone)?"""
        return bool(self.held & self.codes(TAKEOVER)) or self.controls.stick_moved(self.sticks)
