"""Budget-matched PHRL (`phrl-matched`, docs/deviations.md): random advice spending what QDP-HRL spent.

The paper compares QDP-HRL with PHRL at PHRL's own p = 0.2, so QDP-HRL both asks at better moments and
asks less. To separate the two, a matched variant asks at random with

    p = A / G    and a cap of round(A) advice per seed,

where A is the mean advice total of the finished runs being matched (over their seeds) and G their mean
number of steps taken with the return gate open (qdp.study.stats.monitoring_steps). So the
matched runs ask at the matched runs' average rate while the gate is open, and the cap makes the total
equal to A whenever a run's gate stays open at least as long (it then runs out of advice instead of
asking more); a run whose gate closes earlier spends less, and the report shows the measured totals.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from qdp.study.stats import monitoring_steps


def match_advice(runs: list[pd.DataFrame], threshold: float) -> dict:
    """The PHRL setting that spends the mean advice of `runs` (one episodes.csv table per seed)."""
    if not runs:
        raise ValueError("no runs to match")
    totals = [int(run["advice"].sum()) for run in runs]
    gated = [monitoring_steps(run, threshold) for run in runs]
    mean_total, mean_gated = float(np.mean(totals)), float(np.mean(gated))
    p = min(1.0, mean_total / mean_gated) if mean_gated > 0 else 0.0
    return {
        "set": {"advice.bernoulli_p": round(p, 6), "advice.advice_cap": int(math.floor(mean_total + 0.5))},
        "matched_totals": totals, "matched_gate_open_steps": gated,
        "mean_total": mean_total, "mean_gate_open_steps": mean_gated, "return_gate": threshold,
    }


def set_args(record: dict) -> str:
    """The record's settings as `key=value` words for `qdp train --set`."""
    return " ".join(f"{k}={v}" for k, v in record["set"].items())
