"""The words of the advice window (qdp.engine.advice.person): the key legend, the status line, the prompt and the
banners, from what the session has counted."""

from __future__ import annotations

import math

TAKEOVER_BANNER = "YOU ARE STEERING: your action is executed and is advice; release SHIFT (and the sticks) to hand back"
CLOSED_GATE = "the return gate is closed: the agent acts alone"
PAUSED = "PAUSED (P resumes)"


def keys_text(legend: str, pace: str) -> str:
    """What the keys do (`legend`: the card's controls in words) at this pace."""
    if pace == "takeover":
        return f"hold SHIFT to take over and steer ({legend}); P pauses"
    return f"{legend}; SPACE sends yours, A accepts the agent's, N declines, P pauses"


def prompt_text(left: float) -> str:
    """A pause-pace prompt with `left` seconds to answer."""
    return f"ADVICE? ({left:.0f} s) hold keys / move sticks, SPACE sends yours, A accepts the agent's, N declines"


def unsure_text(left: float) -> str:
    """A take-over-pace banner with `left` seconds to go."""
    return f"THE AGENT IS UNSURE ({left:.0f} s): hold SHIFT and steer to take over"


def watching_text(paused: bool, pace: str) -> str:
    """The banner while the agent acts alone."""
    if paused:
        return PAUSED
    return "watching the agent" + ("" if pace == "pause" else ": hold SHIFT to take over")


def status_text(tally: dict[str, int], prompts: int, pace: str, episode: int, step: int, total_steps: int,
                last_return: float) -> str:
    """The status line: where the run is, and what the person has done (with the prompts still to come at this
    rate, pause pace)."""
    total = f"/{total_steps}" if total_steps else ""
    left = ""
    if total_steps and step and prompts:
        left = f", ~{prompts * (total_steps - step) / step:.0f} left at this rate"
    ret = "" if math.isnan(last_return) else f"  last return {last_return:.1f}"
    if pace == "takeover":
        return (f"episode {episode}  step {step}{total}{ret}  take-over steps {tally['takeover']}, "
                f"banners timed out {tally['timeout']}, paced {tally['paced']}")
    return (f"episode {episode}  step {step}{total}{ret}  prompts {prompts}: answered {tally['answer']}, "
            f"accepted {tally['accepted']}, declined {tally['declined']}, timed out {tally['timeout']}; paced "
            f"{tally['paced']}{left}")
