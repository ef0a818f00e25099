"""The advice window a person sees (qdp.engine.advice.person): the env's picture, a banner, the agent's proposal and
the person's action as bars, the keys' legend and a status line. Drawing only: no input, no timing.

Layout, top to bottom, as wide as the env's picture times `scale` (no dead strip): the banner (grey while the
agent acts alone, red while a prompt is open, orange while the person takes over), the picture, one bar per action
dimension under its values in words (the agent's proposal in blue, the person's action in orange; the values that
do nothing shaded, written "off" and drawn as no bar), the legend and the status line.
"""

from __future__ import annotations

import os
import sys

import numpy as np

AGENT, YOU = (80, 170, 255), (255, 150, 30)
BANNERS = {"watch": (60, 60, 60), "prompt": (200, 40, 40), "takeover": (220, 120, 20), "pause": (40, 90, 160),
           "break": (40, 120, 60)}
TEXT, PANEL, SHADE = (255, 255, 255), (20, 20, 20), (55, 55, 55)
MARGIN = 80
"""Pixels of the screen's height left to the title bar and a task bar when the window's scale is capped."""


def wrap(text: str, fits, width: int) -> list[str]:
    """`text` broken at spaces into lines that `fits(line, width)`."""
    lines, line = [], ""
    for word in text.split(" "):
        trial = f"{line} {word}".strip()
        if line and not fits(trial, width):
            lines.append(line)
            line = word
        else:
            line = trial
    return lines + ([line] if line else [])


class Window:
    """A pygame window for one task's controls (a Controls object); opened at the first `draw`."""

    def __init__(self, pygame, controls, title: str, scale: int = 1):
        self.pg, self.controls, self.title = pygame, controls, title
        self.screen = None
        self.frame_top = 0
        self._rescale(int(scale))
        info = pygame.display.Info()  # the screen's size before a window opens (-1 where unknown: no cap)
        real = os.environ.get("SDL_VIDEODRIVER") != "dummy"  # (the dummy driver's 1024x768 is no screen)
        self.room = (info.current_w, info.current_h - MARGIN) if real and info.current_h > 0 else None
        self.capped = False
        """Set when `advice.human_scale` did not fit the screen and the window opened smaller (said once)."""

    def _rescale(self, scale: int) -> None:
        self.scale = scale
        self.font = self.pg.font.Font(None, 20 * scale)
        self.line = self.font.get_linesize()

    def fits(self, text: str, width: int) -> bool:
        return self.font.size(text)[0] <= width - 12 * self.scale

    def draw(self, frame: np.ndarray, agent: np.ndarray, you: np.ndarray | None, banner: str, mode: str,
             legend: str, status: str) -> None:
        """One picture: `frame` (H, W, 3) uint8, the agent's proposal and the person's action (None: not shown)
        in [-1, 1], the banner's text and `mode` (a BANNERS key), the legend and the status line. The first one
        opens the window, at the largest scale up to `advice.human_scale` that fits the screen."""
        if self.screen is None:
            asked = self.scale
            while self.scale > 1 and not self._fits_screen(self._layout(frame, legend, status, banner)[0]):
                self._rescale(self.scale - 1)
            if self.scale < asked:
                self.capped = True
                print(f"qdp: advice.human_scale={asked} makes a window larger than this {self.room[0]}x"
                      f"{self.room[1] + MARGIN} screen: it opens at scale {self.scale}", file=sys.stderr, flush=True)
        pg, s = self.pg, self.scale
        size, (height, width), top, (banner_lines, legend_lines, status_lines) = self._layout(frame, legend, status,
                                                                                             banner)
        if self.screen is None or self.screen.get_size() != size:
            self.screen = pg.display.set_mode(size)
            pg.display.set_caption(self.title)
        self.frame_top = top
        self.screen.fill(PANEL)
        pg.draw.rect(self.screen, BANNERS[mode], (0, 0, width, top))
        for i, text in enumerate(banner_lines):
            self.screen.blit(self.font.render(text, True, TEXT), (6 * s, 4 * s + i * self.line))
        picture = pg.surfarray.make_surface(np.ascontiguousarray(frame.swapaxes(0, 1)))
        if s != 1:
            picture = pg.transform.scale(picture, (width, height))
        self.screen.blit(picture, (0, top))
        y = top + height + 4 * s
        for i, name in enumerate(self.controls.names):
            y = self._bar(i, name, agent[i], None if you is None else you[i], y, width)
        for text in legend_lines + status_lines:
            self.screen.blit(self.font.render(text, True, TEXT), (6 * s, y))
            y += self.line
        pg.display.flip()

    def _layout(self, frame: np.ndarray, legend: str, status: str, banner: str):
        """The window's size at the current scale, the picture's (height, width), the banner's height and the
        wrapped text lines (banner, legend, status)."""
        s = self.scale
        height, width = frame.shape[0] * s, frame.shape[1] * s
        legend_lines, status_lines = wrap(legend, self.fits, width), wrap(status, self.fits, width)
        banner_lines = wrap(banner, self.fits, width)[:2]
        bars = len(self.controls.names) * (2 * self.line + 6 * s)
        top = self.line * 2 + 8 * s
        size = (width, top + height + bars + self.line * (len(legend_lines) + len(status_lines)) + 16 * s)
        return size, (height, width), top, (banner_lines, legend_lines, status_lines)

    def _fits_screen(self, size: tuple[int, int]) -> bool:
        return self.room is None or (size[0] <= self.room[0] and size[1] <= self.room[1])

    def _bar(self, i: int, name: str, agent: float, you: float | None, y: int, width: int) -> int:
        """Dimension i at height y: its values in words, then its bar ([-1, 1] left to right, the values that do
        nothing shaded; a value there draws no bar); returns the next y."""
        pg, s, controls = self.pg, self.scale, self.controls
        words = f"{controls.label(i)}:  agent {controls.word(i, agent)}"
        words += "" if you is None else f",  you {controls.word(i, you)}"
        self.screen.blit(self.font.render(words, True, TEXT), (6 * s, y))
        y += self.line
        left, span, h = 6 * s, width - 12 * s, self.line
        pg.draw.rect(self.screen, (35, 35, 35), (left, y, span, h))
        lo, hi = controls.off[i]
        if lo < hi:
            x0, x1 = (left + int((v + 1) / 2 * span) for v in (max(lo, -1), min(hi, 1)))
            pg.draw.rect(self.screen, SHADE, (x0, y, x1 - x0, h))
        zero = left + span // 2
        pg.draw.line(self.screen, TEXT, (zero, y), (zero, y + h))
        for value, colour, row in ((agent, AGENT, 0), (you, YOU, 1)):
            if value is None or lo <= value <= hi:
                continue
            x = left + int((float(np.clip(value, -1, 1)) + 1) / 2 * span)
            half = h // 2
            pg.draw.rect(self.screen, colour, (min(zero, x), y + row * half + 1, max(abs(x - zero), 2), half - 2))
        return y + h + 6 * s

    def save(self, path) -> None:
        """The window as it is now, as a PNG."""
        self.pg.image.save(self.screen, str(path))
