"""The episode book: per-seed host-side counts of the episodes a run is in, and the episodes.csv row of one
that ended. Rewards come from the envs on the host, so these live in numpy, not on the device."""

from __future__ import annotations

import numpy as np

FIELDS = ("episode", "episode_start", "ep_return", "ep_raw")


def log_columns(logs: tuple[str, ...]) -> list[str]:
    """The episodes.csv columns a query rule's per-episode logs add beyond the standard ones (`disagreement` is
    the standard column disagreement_mean)."""
    return [f"{name}_mean" for name in logs if name != "disagreement"]


class EpisodeBook:
    """episode: completed episodes per seed; episode_start: the global step the current one began at;
    ep_return / ep_raw: its training (shaped) and raw return so far."""

    def __init__(self, seeds: int):
        self.episode = np.zeros(seeds, dtype=np.int64)
        self.episode_start = np.zeros(seeds, dtype=np.int64)
        self.ep_return = np.zeros(seeds)
        self.ep_raw = np.zeros(seeds)

    def row(self, k: int, step: int, counts: dict[str, np.ndarray], advice, success_threshold: float, sigma: float,
            wall: float) -> dict:
        """Close seed k's episode at `step` and return its episodes.csv row (advice: the run's Advice, whose
        totals and R_episode already include this episode; `counts` holds the rule's log sums as `log:<name>`: the
        episode's means; disagreement_mean is NaN for a rule that logs no disagreement)."""
        length = step - self.episode_start[k]
        self.episode[k] += 1
        means = {name[4:]: float(total[k] / length) for name, total in counts.items() if name.startswith("log:")}
        return {
            "episode": int(self.episode[k]), "step": step, "length": int(length),
            "return": float(self.ep_return[k]), "return_raw": float(self.ep_raw[k]),
            "success": int(self.ep_raw[k] > success_threshold),
            "advice": int(counts["advised"][k]), "advice_cumulative": int(advice.advice_total[k]),
            "queries": int(counts["asked"][k]), "queries_cumulative": int(advice.queries_total[k]),
            "rejected_gap": int(counts["rejected"][k]), "abstained": int(counts["abstained"][k]),
            "switches": int(counts["switches"][k]), "sigma": sigma,
            "disagreement_mean": means.pop("disagreement", float("nan")),
            "r_episode": float(advice.r_episode[k]), "wall_time": round(wall, 3),
            **{f"{name}_mean": value for name, value in means.items()},
        }

    def start(self, k: int, step: int) -> None:
        """Seed k begins a new episode at `step`."""
        self.episode_start[k] = step
        self.ep_return[k] = self.ep_raw[k] = 0.0

    def state_dict(self) -> dict:
        return {k: getattr(self, k).copy() for k in FIELDS}

    def load_state_dict(self, state: dict) -> None:
        for k in FIELDS:
            setattr(self, k, state[k].copy())
