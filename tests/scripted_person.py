"""A stand-in for a person at the advice window, for the tests and the demo (scripts/human_demo.py); not part of
the product: it drives qdp.engine.advice.person's window through pygame's event queue, as a gamepad would."""

import threading
import time

import torch

from qdp.engine.advice.controls import BUTTONS
from qdp.engine.advice.person import HumanAdvisor


def human_of(trainer) -> HumanAdvisor:
    """The trainer's HumanAdvisor, inside noise models if any."""
    human = trainer.advice.advisor
    while not isinstance(human, HumanAdvisor):
        human = human.inner
    return human


class ScriptedPerson(threading.Thread):
    """A stand-in for a person (tests, the demo) driving `trainer`'s human advisor with `policy`'s actions.

    Pause pace: answers each prompt `delay` seconds after it opens by posting the stick motions of the card's
    mapping and then button 0 (send), as a gamepad would; every `accept_every`-th prompt it presses button 2
    (accept the agent's) instead; `answer=False`: never answers. Takeover pace: when a banner goes up, it holds
    SHIFT for `hold` env steps, moving the sticks to the policy's action for the state on screen."""

    def __init__(self, trainer, policy, delay: float = 0.0, answer: bool = True, accept_every: int = 0,
                 hold: int = 10):
        super().__init__(daemon=True)
        self.trainer, self.policy, self.delay, self.answer = trainer, policy, delay, answer
        self.accept_every, self.hold = accept_every, hold
        self.done, self.answered, self.accepted, self.takeovers = threading.Event(), 0, 0, 0

    def train(self) -> None:
        """Run the trainer with this person answering its prompts, then stop answering and close the trainer."""
        self.start()
        try:
            self.trainer.run()
        finally:
            self.done.set()
            self.trainer.close()

    def run(self) -> None:
        human = human_of(self.trainer)
        if human.pace == "takeover":
            return self._take_over(human)
        seen = None
        while not self.done.is_set():
            asking = human.asking
            if asking is None or asking is seen or not self.answer:
                time.sleep(0.001)
                continue
            seen = asking
            time.sleep(self.delay)
            if self.accept_every and (self.answered + self.accepted + 1) % self.accept_every == 0:
                self._button(BUTTONS["accept"])
                self.accepted += 1
                continue
            self._sticks(human, asking)
            self._button(BUTTONS["send"])
            self.answered += 1

    def _take_over(self, human: HumanAdvisor) -> None:
        import pygame

        try:
            self._take_overs(human, pygame)
        except pygame.error:  # the run ended and closed the window while this person was steering
            if not self.done.is_set():
                raise

    def _take_overs(self, human: HumanAdvisor, pygame) -> None:
        shift = pygame.key.key_code("left shift")
        while not self.done.is_set():
            if not human.banner_until or human.paused:
                time.sleep(0.001)
                continue
            time.sleep(self.delay)
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=shift, mod=0, unicode=""))
            until, seen = human.step + self.hold, None
            while human.step < until and not self.done.is_set():
                if human.seen is not seen:  # a new step on screen: steer for it
                    seen = human.seen
                    self._sticks(human, seen)
                time.sleep(0.001)
            for stick in human.controls.axes:  # sticks back to the centre: a moved stick takes over too
                if stick is not None:
                    pygame.event.post(pygame.event.Event(pygame.JOYAXISMOTION, axis=stick[0], value=0.0, joy=0,
                                                         instance_id=0))
            pygame.event.post(pygame.event.Event(pygame.KEYUP, key=shift, mod=0, unicode=""))
            self.takeovers += 1
            while human.banner_until and not self.done.is_set():  # this banner is answered: wait for the next
                time.sleep(0.001)

    def _sticks(self, human: HumanAdvisor, obs) -> None:
        import pygame

        with torch.no_grad():
            action = self.policy(torch.from_numpy(obs).view(1, 1, -1)).view(-1).numpy()
        for value, stick in zip(action, human.controls.axes):
            if stick is not None:  # action = sign * stick position
                pygame.event.post(pygame.event.Event(pygame.JOYAXISMOTION, axis=stick[0],
                                                     value=float(stick[1] * value), joy=0, instance_id=0))

    @staticmethod
    def _button(button: int) -> None:
        import pygame

        pygame.event.post(pygame.event.Event(pygame.JOYBUTTONDOWN, button=button, joy=0, instance_id=0))
