"""A stand-in for a person at the advice window, for the tests and the demo (scripts/human_demo.py); not part of
the product: it drives qdp.engine.advice.person's window through pygame's event queue, as a gamepad would."""

import threading
import time

import torch

from qdp.engine.advice.person import HumanAdvisor


class ScriptedPerson(threading.Thread):
    """A stand-in for a person (tests, the demo): answers each prompt of `trainer`'s human advisor with
    `policy`'s action for the asked observation, `delay` seconds after it opens, by posting the stick motions of
    the card's mapping and then button 0, as a gamepad would; or never answers (`answer=False`)."""

    def __init__(self, trainer, policy, delay: float = 0.0, answer: bool = True):
        super().__init__(daemon=True)
        self.trainer, self.policy, self.delay, self.answer = trainer, policy, delay, answer
        self.done, self.answered = threading.Event(), 0

    def train(self) -> None:
        """Run the trainer with this person answering its prompts, then stop answering and close the trainer."""
        self.start()
        try:
            self.trainer.run()
        finally:
            self.done.set()
            self.trainer.close()

    def run(self) -> None:
        import pygame

        human = self.trainer.advice.advisor
        while not isinstance(human, HumanAdvisor):  # inside noise models, if any
            human = human.inner
        seen = None
        while not self.done.is_set():
            asking = human.asking
            if asking is None or asking is seen or not self.answer:
                time.sleep(0.001)
                continue
            seen = asking
            time.sleep(self.delay)
            with torch.no_grad():
                action = self.policy(torch.from_numpy(asking).view(1, 1, -1)).view(-1).numpy()
            for value, stick in zip(action, human.controls.axes):
                if stick is not None:  # action = sign * stick position
                    pygame.event.post(pygame.event.Event(pygame.JOYAXISMOTION, axis=stick[0],
                                                         value=float(stick[1] * value), joy=0, instance_id=0))
            pygame.event.post(pygame.event.Event(pygame.JOYBUTTONDOWN, button=0, joy=0, instance_id=0))
            self.answered += 1
