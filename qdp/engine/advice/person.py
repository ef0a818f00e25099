"""A real person as the advisor: a pygame window shows the env; when the gate asks, the person answers by
keyboard or gamepad (the task card's `human_controls` map keys and sticks to the action's dimensions).

Pace `pause`: the env waits at each prompt until the person sends an action (Space / Enter / gamepad button
0), declines (N / Backspace / button 1), or `advice.human_timeout` seconds pass (abstain). Pace `realtime`: the
env runs at `advice.human_fps` while the person watches, and a prompt takes whatever the person holds at that
moment (nothing held: abstain). Every prompt goes to the advice log (qdp.engine.advice.log). Closing the window
stops the run as SIGINT does (checkpoint, resumable). One seed only: a person advises one agent.

The window reads input from pygame's event queue only (key and stick events), so a scripted person that posts
events (tests, the demo) drives it exactly as a keyboard does.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import numpy as np
import torch

from qdp.engine.advice.advisors import Advisor
from qdp.engine.advice.log import LOG_NAME, AdviceLog
from qdp.errors import ConfigError

DEADZONE = 0.15
"""A stick counts as held beyond this |value|."""
SEND_KEYS, DECLINE_KEYS = ("space", "return"), ("n", "backspace")
BANNER = "ADVICE? hold keys / move sticks, SPACE sends, N declines"


class Controls:
    """The card's `human_controls`: one entry per action dimension with `minus`/`plus` key names, the `rest`
    value (nothing held) and optionally a gamepad `axis` (with `invert`)."""

    def __init__(self, task: str, entries: tuple, act_dim: int):
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame

        if not entries:
            raise ConfigError(f"task '{task}' has no human_controls in its card: no keyboard/gamepad mapping for its "
                              f"{act_dim} action dimensions, so a person cannot advise it")
        if len(entries) != act_dim:
            raise ConfigError(f"task '{task}': human_controls has {len(entries)} entries for {act_dim} action "
                              "dimensions")
        self.names, self.rest, self.axes, self.keys = [], [], [], []
        for i, entry in enumerate(entries):
            try:
                keys = tuple(pygame.key.key_code(entry[side]) if entry.get(side) else None
                             for side in ("minus", "plus"))
            except ValueError as err:
                raise ConfigError(f"task '{task}': human_controls[{i}]: unknown key name ({err})") from None
            self.names.append(str(entry.get("name", f"a{i}")))
            self.rest.append(float(entry.get("rest", 0.0)))
            self.axes.append((int(entry["axis"]), -1.0 if entry.get("invert") else 1.0) if "axis" in entry else None)
            self.keys.append(keys)

    def action(self, held: set[int], sticks: dict[int, float]) -> tuple[np.ndarray, bool]:
        """The action (act_dim,) in [-1, 1] that the held keys and sticks give, and whether any is held."""
        out, active = np.array(self.rest, dtype=np.float32), False
        for i, ((minus, plus), axis) in enumerate(zip(self.keys, self.axes)):
            if axis is not None and abs(sticks.get(axis[0], 0.0)) > DEADZONE:
                out[i], active = np.clip(axis[1] * sticks[axis[0]], -1.0, 1.0), True
            elif plus in held and minus not in held:
                out[i], active = 1.0, True
            elif minus in held and plus not in held:
                out[i], active = -1.0, True
        return out, active


class HumanAdvisor(Advisor):
    """A person at a pygame window, advising seed 0 (the only seed). `frame()` gives the env's RGB frame."""

    def __init__(self, card, advice_cfg, obs_dim: int, act_dim: int, frame, folder: Path, device: torch.device):
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or os.environ.get("SDL_VIDEODRIVER")):
            raise ConfigError("advice.advisor=human needs a display: none is set (DISPLAY); run on a desktop, or under "
                              "`xvfb-run` to watch nothing, or set SDL_VIDEODRIVER=dummy for a scripted person")
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame

        for part in (pygame.display, pygame.font, pygame.joystick):  # not the mixer: no sound card needed
            part.init()
        self.pad = [pygame.joystick.Joystick(i) for i in range(pygame.joystick.get_count())]
        self.pygame, self.frame, self.device, self.card = pygame, frame, device, card
        self.controls = Controls(card.id, card.human_controls, act_dim)
        self.timeout, self.pace, self.fps = advice_cfg.human_timeout, advice_cfg.human_pace, advice_cfg.human_fps
        self.log = AdviceLog(Path(folder) / LOG_NAME, obs_dim, act_dim)
        self.screen = None  # opened at the first picture (the env has been reset by then)
        self.font = pygame.font.Font(None, 24)
        self.held, self.sticks, self.stop, self.last_draw = set(), {}, False, time.monotonic()
        self.prompts = 0
        self.asking = None
        """While a prompt waits for the person (pause): the observation asked about (what a scripted person reads)."""
        self.record: Path | None = None
        """When set: a PNG of the window at each prompt goes here (prompt0001.png, ...; the demo recording)."""

    # ---- the protocol -------------------------------------------------------------------------
    def __call__(self, obs, agent, ask, step):
        self._events()
        asked = bool(ask[0])  # a person is slow anyway: one host sync per step is nothing here
        agent_np = agent[0].cpu().numpy()
        if self.pace == "realtime":
            self._draw(agent_np, prompt=asked)
            self._pace()
        if not asked:
            return agent, torch.zeros(1, dtype=torch.bool, device=self.device)
        self.prompts += 1
        start, wall = time.monotonic(), time.time()
        if self.pace == "realtime":
            action, answered = self.controls.action(self.held, self.sticks)
            how = "held" if answered else "idle"
        else:
            self.asking = obs[0].cpu().numpy()
            try:
                action, answered, how = self._wait(agent_np, start)
            finally:
                self.asking = None
        latency = time.monotonic() - start
        self.log.write(step, obs[0].cpu().numpy(), agent_np, action, answered, how, wall, latency)
        return torch.from_numpy(action).to(self.device).unsqueeze(0), torch.tensor([answered], device=self.device)

    def start(self) -> None:
        self.log.log.reset()  # a fresh run: no prompts of a killed attempt

    def state_dict(self) -> dict:
        return {"log": self.log.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        if "log" in state:
            self.log.load_state_dict(state["log"])

    def interrupt(self) -> None:
        self.stop = True

    def close(self) -> None:
        self.pygame.display.quit()

    # ---- the window ---------------------------------------------------------------------------
    def _wait(self, agent: np.ndarray, start: float) -> tuple[np.ndarray, bool, str]:
        pg = self.pygame
        if self.record is not None:
            self._draw(agent, prompt=True, left=self.timeout)
            self.screenshot(Path(self.record) / f"prompt{self.prompts:04d}.png")
        while True:
            left = self.timeout - (time.monotonic() - start)
            if self.stop:
                return agent, False, "closed"
            if left <= 0:
                return agent, False, "timeout"
            for event in self._events():
                if self._is(event, SEND_KEYS, 0):
                    return self.controls.action(self.held, self.sticks)[0], True, "answer"
                if self._is(event, DECLINE_KEYS, 1):
                    return agent, False, "declined"
            self._draw(agent, prompt=True, left=left)
            pg.time.wait(10)

    def _is(self, event, keys: tuple[str, ...], button: int) -> bool:
        pg = self.pygame
        return ((event.type == pg.KEYDOWN and event.key in {pg.key.key_code(k) for k in keys})
                or (event.type == pg.JOYBUTTONDOWN and event.button == button))

    def _events(self) -> list:
        """Drain the queue, tracking held keys and stick positions; a closed window stops the run."""
        pg, events = self.pygame, self.pygame.event.get()
        for event in events:
            if event.type == pg.KEYDOWN:
                self.held.add(event.key)
            elif event.type == pg.KEYUP:
                self.held.discard(event.key)
            elif event.type == pg.JOYAXISMOTION:
                self.sticks[event.axis] = float(event.value)
            elif event.type == pg.QUIT and not self.stop:
                self.stop = True
                signal.raise_signal(signal.SIGINT)  # the trainer checkpoints and stops, as on Ctrl-C
        return events

    def _draw(self, agent: np.ndarray, prompt: bool, left: float | None = None) -> None:
        pg = self.pygame
        frame = np.asarray(self.frame())
        if self.screen is None:
            self.screen = pg.display.set_mode((max(frame.shape[1], 640), frame.shape[0] + 60))
            pg.display.set_caption(f"QDP-HRL: advise the agent on {self.card.id}")
        self.screen.fill((20, 20, 20))
        self.screen.blit(pg.surfarray.make_surface(frame.swapaxes(0, 1)), (0, 60))
        if prompt:
            pg.draw.rect(self.screen, (200, 40, 40), (0, 0, self.screen.get_width(), 60))
            text = BANNER + (f" ({left:.0f} s)" if left is not None else "")
            self.screen.blit(self.font.render(text, True, (255, 255, 255)), (8, 6))
        mine, _ = self.controls.action(self.held, self.sticks)
        line = "agent " + " ".join(f"{n}={a:+.2f}" for n, a in zip(self.controls.names, agent))
        line += "   you " + " ".join(f"{n}={a:+.2f}" for n, a in zip(self.controls.names, mine))
        self.screen.blit(self.font.render(line, True, (255, 255, 255)), (8, 34))
        pg.display.flip()

    def _pace(self) -> None:
        wait = 1.0 / self.fps - (time.monotonic() - self.last_draw)
        if wait > 0:
            time.sleep(wait)
        self.last_draw = time.monotonic()

    def screenshot(self, path: Path) -> None:
        """Save the window as it is now (PNG)."""
        self.pygame.image.save(self.screen, str(path))
