"""A real person as the advisor: a pygame window shows the env live; the person answers the rule's prompts by
keyboard or gamepad (the task card's `human_controls` map keys and sticks to the action's dimensions), or takes
over. One seed only: a person advises one agent. The keys and both paces, as a person meets them: docs/person.md.

Both paces show every env step at `advice.human_fps` (0: the env's render rate). Pace `pause`: at a prompt the env
waits for the person's action (sent: advice), an acceptance of the agent's proposal (`accepted`: no advice, it
corrects nothing), a decline or `advice.human_timeout` seconds (abstains). Pace `takeover`: the env never waits;
while the person holds SHIFT (or a stick) and the return gate is open (the advice cap not reached), the person's
action is executed and is advice (`is_intervention`, as gym-hil logs it); the rule's own prompts raise a banner for
`human_timeout` seconds. P pauses either (and a prompt's countdown); the rule's prompts pass the pacing policy first
(qdp.engine.advice.pacing). Every prompt, paced one and take-over step goes to the advice log
(qdp.engine.advice.log). Closing the window stops the run as SIGINT does (checkpoint, resumable).

The window's input is qdp.engine.advice.person_input (pygame's event queue only, so a scripted person that posts
events drives it exactly as a keyboard does), its pictures qdp.engine.advice.person_screen, its words
qdp.engine.advice.person_words.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np
import torch

from qdp.engine.advice import person_words as words
from qdp.engine.advice.advisors import Advisor
from qdp.engine.advice.controls import ACCEPT, BUTTONS, DECLINE, SEND, Controls
from qdp.engine.advice.log import SESSION_END, AdviceLog
from qdp.engine.advice.pacing import Pacing
from qdp.engine.advice.person_input import PersonInput
from qdp.engine.advice.person_screen import PersonScreen
from qdp.errors import ConfigError
from qdp.runfiles import ADVICE_LOG

WAIT_NOTICE_S = 2.0
"""A prompt open this long prints "waiting for you in the window" to the terminal (once per prompt)."""
STEADY_S = 5.0
"""Seconds an episode must have lasted on screen to end with a break screen (`advice.human_break`)."""


class HumanAdvisor(Advisor):
    """A person at a pygame window, advising seed 0 (the only seed). `frame()` gives the env's RGB frame."""

    def __init__(self, card, advice_cfg, obs_dim: int, act_dim: int, frame, folder: Path, device: torch.device,
                 total_steps: int = 0, render_fps: float = 30.0):
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or os.environ.get("SDL_VIDEODRIVER")):
            raise ConfigError("advice.advisor=human needs a display: none is set (DISPLAY); run on a desktop, or under "
                              "`xvfb-run` to watch nothing, or set SDL_VIDEODRIVER=dummy for a scripted person")
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame

        for part in (pygame.display, pygame.font, pygame.joystick):  # not the mixer: no sound card needed
            part.init()
        self.pad = [pygame.joystick.Joystick(i) for i in range(pygame.joystick.get_count())]
        self.pygame, self.device, self.card = pygame, device, card
        self.controls = Controls(card.id, card.human_controls, act_dim)
        self.timeout, self.pace = advice_cfg.human_timeout, advice_cfg.human_pace
        self.break_s, self.total_steps = advice_cfg.human_break, total_steps
        self.takes_over = self.pace == "takeover"
        self.input = PersonInput(pygame, self.controls)
        self.pacing = Pacing(advice_cfg.human_per_minute, advice_cfg.human_min_gap, card.human_quiet)
        self.log = AdviceLog(Path(folder) / ADVICE_LOG, obs_dim, act_dim)
        self.screen = PersonScreen(pygame, self.controls, frame, f"QDP-HRL: advise the agent on {card.id}",
                                   advice_cfg.human_scale, advice_cfg.human_fps or render_fps, self.keys_text,
                                   self.status_text, self.input.events)
        self.tally = dict.fromkeys(("answer", "accepted", "declined", "timeout", "paced", "takeover"), 0)
        self.step, self.episode, self.last_return, self.banner_until = 0, 1, float("nan"), 0.0
        self.seen = np.zeros(obs_dim, dtype=np.float32)
        """The observation of the step on screen."""
        self.proposed = np.zeros(act_dim, dtype=np.float32)
        """The agent's proposal at that step."""
        self.episode_began = time.monotonic()
        """When the episode on screen began (wall clock): an episode shorter than STEADY_S gets no break screen."""
        self.stopped_in_prompt = None
        """The step whose open prompt ended with the session (its row says closed/stopped already)."""
        self.asking = None
        """While a prompt waits for the person (pause): the observation asked about (what a scripted person reads)."""
        print(f"qdp: you advise in a window ({self.pace}; it opens when the run starts): {self.keys_text()}",
              file=sys.stderr, flush=True)

    @property
    def paused(self) -> bool:
        """Whether the person paused the env (P)."""
        return self.input.paused

    @property
    def stop(self) -> str | bool:
        """Why the session stops ("closed", "stopped"), False while it runs."""
        return self.input.stop

    @property
    def prompts(self) -> int:
        """Prompts shown so far (answered, accepted, declined or timed out)."""
        return sum(self.tally[k] for k in ("answer", "accepted", "declined", "timeout"))

    # ---- the protocol -------------------------------------------------------------------------
    def __call__(self, obs, agent, ask, step, may=None):
        self.step = step
        self.input.events()
        self._hold_while_paused()
        asked = bool(ask[0])  # a person is slow anyway: one host sync per step is nothing here
        agent_np, obs_np = agent[0].cpu().numpy(), obs[0].cpu().numpy()
        self.seen, self.proposed = obs_np, agent_np
        if self.pace == "takeover":
            return self._takeover(obs_np, agent_np, agent, asked, bool(may[0]) if may is not None else False)
        if asked and self.pacing.why_not(step, obs_np):
            self._write(step, obs_np, agent_np, agent_np, False, "paced", time.time(), 0.0)
            asked = False
        if not asked:
            self._show(agent_np, None, "watch")
            return agent, torch.zeros(1, dtype=torch.bool, device=self.device)
        self.pacing.show(step)
        start, wall = time.monotonic(), time.time()
        self.asking = obs_np
        try:
            action, answered, how = self._wait(agent_np, start)
        finally:
            self.asking = None
        self._write(step, obs_np, agent_np, action, answered, how, wall, time.monotonic() - start)
        return torch.from_numpy(action).to(self.device).unsqueeze(0), torch.tensor([answered], device=self.device)

    def end_episodes(self, done: list[int], returns=None) -> None:
        self.episode += 1
        self.last_return = float(returns[0]) if returns is not None else float("nan")
        self.pacing.episode_started(self.step)
        now, lasted = time.monotonic(), time.monotonic() - self.episode_began
        self.episode_began = now
        if lasted < STEADY_S:  # short episodes roll on under the watching banner (the status line has the return):
            return             # a break every few seconds would make the banner flicker
        if self.break_s > 0 and not self.stop:  # a short break between episodes (display only: no number changes)
            until = time.monotonic() + self.break_s
            self.screen.hold("break", f"episode {self.episode - 1} ended: return {self.last_return:.1f}; the next "
                             "one starts", lambda: time.monotonic() < until and not self.stop)

    def start(self) -> None:
        self.log.log.reset()  # a fresh run: no prompts of a killed attempt

    def state_dict(self) -> dict:
        return {"log": self.log.state_dict(), "pacing": self.pacing.state_dict(), "tally": dict(self.tally),
                "episode": self.episode, "last_return": self.last_return}

    def load_state_dict(self, state: dict) -> None:
        if "log" in state:
            self.log.load_state_dict(state["log"])
        self.pacing.load_state_dict(state.get("pacing", {}))
        self.tally.update(state.get("tally", {}))
        self.episode, self.last_return = state.get("episode", 1), state.get("last_return", float("nan"))

    def interrupt(self) -> None:
        self.input.stop = self.input.stop or "stopped"

    def stop_reason(self) -> str | None:
        return self.stop or None

    def end_session(self, reason: str) -> None:
        """The advice log's last row of the session: the prompt open at the stop says it already; else a
        window_closed / run_stopped row at the step the run stopped at."""
        if self.stopped_in_prompt != self.step:
            self._write(self.step, self.seen, self.proposed, self.proposed, False, SESSION_END[reason], time.time(),
                        0.0)

    def close(self) -> None:
        self.pygame.display.quit()

    # ---- pause: wait at a prompt --------------------------------------------------------------
    def _wait(self, agent: np.ndarray, start: float) -> tuple[np.ndarray, bool, str]:
        noticed, paused_for = False, 0.0
        if self.screen.record is not None:
            self.screen.draw(agent, self.input.action(), "prompt", words.prompt_text(self.timeout))
            self.screen.prompt_opened(self.prompts + 1)
        while True:
            if self.paused:
                paused_for += self._hold_while_paused()
            left = self.timeout - (time.monotonic() - start - paused_for)
            if self.stop:
                self.stopped_in_prompt = self.step
                return agent, False, "closed" if self.stop == "closed" else "stopped"
            if left <= 0:
                return agent, False, self._count("timeout")
            for event in self.input.events():
                if self.input.pressed(event, SEND, BUTTONS["send"]):
                    return self.input.action(), True, self._count("answer")
                if self.input.pressed(event, ACCEPT, BUTTONS["accept"]):
                    return agent, False, self._count("accepted")
                if self.input.pressed(event, DECLINE, BUTTONS["decline"]):
                    return agent, False, self._count("declined")
            if not noticed and time.monotonic() - start > WAIT_NOTICE_S:
                noticed = True
                print(f"qdp: waiting for you in the window (prompt {self.prompts + 1}, step {self.step})",
                      file=sys.stderr, flush=True)
            self.screen.draw(agent, self.input.action(), "prompt", words.prompt_text(left))
            self.pygame.time.wait(10)

    # ---- takeover: the env runs on ------------------------------------------------------------
    def _takeover(self, obs_np, agent_np, agent, asked: bool, may: bool):
        """One step of take-over pace: one advice-log row at most (the replay reads one per step): `takeover` if the
        person steers where the rule asks or lets anyone, else for a rule's prompt `paced` or `banner`."""
        now, wall = time.monotonic(), time.time()
        mine, taking = self.input.action(), self.input.taking_over()
        if taking and (may or asked):
            self.banner_until = 0.0
            self._write(self.step, obs_np, agent_np, mine, True, self._count("takeover"), wall, 0.0, intervention=True)
            self._show(agent_np, mine, "takeover", words.TAKEOVER_BANNER)
            self.screen.took_over(self.step, self.tally["takeover"])
            return torch.from_numpy(mine).to(self.device).unsqueeze(0), torch.ones(1, dtype=torch.bool,
                                                                                   device=self.device)
        if asked and self.pacing.why_not(self.step, obs_np):
            self._write(self.step, obs_np, agent_np, agent_np, False, "paced", wall, 0.0)
        elif asked:
            self.pacing.show(self.step)
            self.banner_until = max(self.banner_until, now + self.timeout)
            self._write(self.step, obs_np, agent_np, agent_np, False, "banner", wall, 0.0)
        if self.banner_until and now > self.banner_until:
            self.banner_until = 0.0
            self._count("timeout")
        if self.banner_until:
            self._show(agent_np, mine, "prompt", words.unsure_text(self.banner_until - now))
        else:
            self._show(agent_np, mine if taking else None, "watch", None if may else words.CLOSED_GATE)
        return agent, torch.zeros(1, dtype=torch.bool, device=self.device)

    # ---- the window ---------------------------------------------------------------------------
    def keys_text(self) -> str:
        return words.keys_text(self.controls.legend(), self.pace)

    def status_text(self) -> str:
        return words.status_text(self.tally, self.prompts, self.pace, self.episode, self.step, self.total_steps,
                                 self.last_return)

    def _show(self, agent: np.ndarray, mine, mode: str, banner: str | None = None) -> None:
        self.screen.show(agent, mine, mode, banner or words.watching_text(self.paused, self.pace))

    def _hold_while_paused(self) -> float:
        """While paused (P), keep the window alive and wait; returns the seconds waited."""
        return self.screen.hold("pause", words.PAUSED, lambda: self.paused and not self.stop)

    def _count(self, how: str) -> str:
        self.tally[how] += 1
        return how

    def _write(self, step, obs, agent, action, answered, how, wall, latency, intervention=False) -> None:
        if how == "paced":
            self.tally["paced"] += 1
        self.log.write(step, obs, agent, action, answered, how, wall, latency, intervention)
