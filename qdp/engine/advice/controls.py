"""A person's keys and sticks for one task: the card's `human_controls` as an action, and the words the window
shows for it (qdp.engine.advice.person asks, qdp.engine.advice.window draws)."""

from __future__ import annotations

import os

import numpy as np

from qdp.errors import ConfigError

DEADZONE = 0.15
"""A stick counts as held beyond this |value|."""
SEND, ACCEPT, DECLINE, PAUSE = ("space", "return"), ("a", "tab"), ("n", "backspace"), ("p",)
BUTTONS = {"send": 0, "decline": 1, "accept": 2}
TAKEOVER = ("left shift", "right shift")

class Controls:
    """The card's `human_controls`: one entry per action dimension with `minus`/`plus` key names, the `rest`
    value (nothing held), optionally a gamepad `axis` (with `invert`), the words for its two directions
    (`minus_label`, `plus_label`) and the interval of values that do nothing (`idle`, shown "off")."""

    def __init__(self, task: str, entries: tuple, act_dim: int):
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame

        if not entries:
            raise ConfigError(f"task '{task}' has no human_controls in its card: no keyboard/gamepad mapping for its "
                              f"{act_dim} action dimensions, so a person cannot advise it")
        if len(entries) != act_dim:
            raise ConfigError(f"task '{task}': human_controls has {len(entries)} entries for {act_dim} action "
                              "dimensions")
        self.names, self.rest, self.axes, self.keys, self.off, self.sides, self.key_names = [], [], [], [], [], [], []
        for i, entry in enumerate(entries):
            try:
                keys = tuple(pygame.key.key_code(entry[side]) if entry.get(side) else None
                             for side in ("minus", "plus"))
            except ValueError as err:
                raise ConfigError(f"task '{task}': human_controls[{i}]: unknown key name ({err})") from None
            off = entry.get("idle", [entry.get("rest", 0.0)] * 2)
            if len(off) != 2 or off[0] > off[1]:
                raise ConfigError(f"task '{task}': human_controls[{i}].idle must be [low, high], got {off}")
            self.names.append(str(entry.get("name", f"a{i}")))
            self.rest.append(float(entry.get("rest", 0.0)))
            self.axes.append((int(entry["axis"]), -1.0 if entry.get("invert") else 1.0) if "axis" in entry else None)
            self.keys.append(keys)
            self.key_names.append((entry.get("minus"), entry.get("plus")))
            self.off.append((float(off[0]), float(off[1])))
            self.sides.append((entry.get("minus_label", "-"), entry.get("plus_label", "+")))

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

    def stick_moved(self, sticks: dict[int, float]) -> bool:
        return any(axis is not None and abs(sticks.get(axis[0], 0.0)) > DEADZONE for axis in self.axes)

    def word(self, i: int, value: float) -> str:
        """Dimension i's value for the eye: "off" where it does nothing, else the direction's word and size."""
        lo, hi = self.off[i]
        if lo <= value <= hi:
            return "off"
        minus, plus = self.sides[i]
        return f"{plus if value > 0 else minus} {abs(value):.2f}"

    def label(self, i: int) -> str:
        return self.names[i]

    def legend(self) -> str:
        """The task's keys in words: which key pushes which dimension which way."""
        parts = []
        for i, name in enumerate(self.names):
            for key, side in zip(self.key_names[i], self.sides[i]):
                if key:
                    parts.append(f"{key.upper()}: {name} {side}")
        return ", ".join(parts)
