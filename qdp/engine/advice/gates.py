"""Query rules: when the agent asks for advice. Pure functions of tensors (no env, no global RNG).

Shapes: E = seeds. The queue Que is a (E, n) window whose empty slots hold -inf, newest last.
"""

from __future__ import annotations

import torch


def empty_queue(seeds: int, length: int, prefill: int = 0, device=None) -> torch.Tensor:
    """Que at the start (Algorithm 1 line 2): (E, n) of -inf, the last `prefill` slots 0."""
    queue = torch.full((seeds, length), float("-inf"), device=device)
    if prefill:
        queue[:, length - prefill:] = 0.0
    return queue


def disagreement(q: torch.Tensor, absolute: bool = False) -> torch.Tensor:
    """I(s) = Q1(s, a) - Q2(s, a), paper eq. 6. q: (E, 2) -> (E,)."""
    diff = q[:, 0] - q[:, 1]
    return diff.abs() if absolute else diff


def return_gate(r_episode: torch.Tensor, threshold: float) -> torch.Tensor:
    """R_episode < I_R, paper eq. 8. r_episode (E,), NaN before the first episode (gate open) -> (E,) bool."""
    return torch.isnan(r_episode) | (r_episode < threshold)


def qdp_query(i_s: torch.Tensor, queue: torch.Tensor, r_episode: torch.Tensor, threshold: float):
    """QDP rule, paper eq. 7 and 8: ask iff I(s) > max(Que) and R_episode < I_R.

    max(Que) is read before I(s) is pushed; an empty queue (all -inf) blocks nothing.
    i_s (E,), queue (E, n), r_episode (E,) -> (ask (E,) bool, new queue (E, n)).
    """
    ask = (i_s > queue.max(dim=1).values) & return_gate(r_episode, threshold)
    return ask, push(queue, i_s)


def push(queue: torch.Tensor, value: torch.Tensor) -> torch.Tensor:
    """FIFO push: drop the oldest (first) column, append `value` (E,) as the newest."""
    return torch.cat([queue[:, 1:], value.unsqueeze(1)], dim=1)


def bernoulli_query(uniform: torch.Tensor, p: float, r_episode: torch.Tensor, threshold: float) -> torch.Tensor:
    """PHRL rule: ask with probability p each step, under the same return gate (eq. 8).

    uniform (E,) draws in [0, 1) -> (E,) bool.
    """
    return (uniform < p) & return_gate(r_episode, threshold)


def empty_window(seeds: int, length: int, device=None) -> torch.Tensor:
    """A rule's window of recent scores: (E, length) of -inf (empty slots), newest last (`push`)."""
    return torch.full((seeds, length), float("-inf"), device=device)


def window_threshold(window: torch.Tensor, rate: float) -> torch.Tensor:
    """Per seed, the score that a new score must exceed to be among the top `rate` of the window's filled values:
    the k-th largest filled value with k = max(1, round(rate x (filled + 1))), so an i.i.d. score exceeds it with
    probability k / (filled + 1) ~ rate (ThriftyDAgger's threshold from a target query rate, set online). An empty
    window gives -inf (ask). window (E, n), -inf where empty -> (E,)."""
    return window_thresholds(window, (rate,))[0]


def window_thresholds(window: torch.Tensor, rates: tuple[float, ...]) -> tuple[torch.Tensor, ...]:
    """`window_threshold` at several rates from one sort of the window (the hysteresis rule's start and stop)."""
    filled = (window > float("-inf")).sum(dim=1)
    ordered = window.sort(dim=1, descending=True).values
    out = []
    for rate in rates:
        k = torch.clamp(torch.round(rate * (filled + 1).float()).long(), min=1)
        k = torch.minimum(k, torch.clamp(filled, min=1))
        out.append(ordered.gather(1, (k - 1).unsqueeze(1)).squeeze(1))
    return tuple(out)


def hysteresis_query(score: torch.Tensor, asking: torch.Tensor, start: torch.Tensor, stop: torch.Tensor,
                     r_episode: torch.Tensor, threshold: float) -> torch.Tensor:
    """LazyDAgger's switch: a seed not asking starts when its score exceeds `start`; one asking goes on while its
    score stays at or above `stop` (<= start), so the person is switched in and out less often. The return gate
    closes it either way. score, asking, start, stop, r_episode (E,) -> the new asking (E,) bool."""
    keep = torch.where(asking, score >= stop, score > start)
    return keep & return_gate(r_episode, threshold)


def update_return_average(r_episode: float, episode_return: float, mode: str, weight: float) -> float:
    """R_episode after a completed episode: `ema` R <- w R + (1 - w) G (first episode: G), or `last`."""
    if mode == "last" or r_episode != r_episode:  # NaN: no episode completed yet
        return episode_return
    return weight * r_episode + (1.0 - weight) * episode_return
