"""What advice cost the advisor, per seed of a run: prompts, answers, latency, and the minutes a person was asked
to watch (`qdp cost OUT`; the end of a human run prints it).

Minutes asked to watch: the steps during which the return gate was open (the person monitors while
R_episode < I_R, paper §IV), at the env's render rate (what a person watching in real time spends; comparable
between simulated and human runs), and for a human run also the wall-clock minutes of those episodes.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from qdp.engine.advice.log import LOG_NAME
from qdp.errors import ConfigError
from qdp.study.stats import monitoring_steps


def render_fps(card) -> float:
    """The env's own render rate (gymnasium metadata), frames per second."""
    from qdp.tasks import make_env

    env = make_env(card)
    try:
        return float(env.unwrapped.metadata.get("render_fps") or 30)
    finally:
        env.close()


def wall_watch_minutes(episodes: pd.DataFrame, gate: float) -> float:
    """Wall-clock minutes of the episodes during which the return gate was open (episodes.csv's wall_time is the
    run's clock at each episode's end)."""
    episodes = episodes.sort_values("episode")
    previous = episodes["r_episode"].shift(1)
    open_gate = previous.isna() | (previous < gate)
    durations = episodes["wall_time"].diff().fillna(episodes["wall_time"])
    return float(durations[open_gate].sum() / 60.0)


def seed_cost(episodes: pd.DataFrame, log: pd.DataFrame | None, gate: float, fps: float) -> dict:
    """One seed's cost; `log` is its advice_log.csv (a human or replayed run) or None (a simulated advisor)."""
    watch = monitoring_steps(episodes.sort_values("episode"), gate)
    row = {"episodes": len(episodes), "prompts": int(episodes["queries"].sum()),
           "advised": int(episodes["advice"].sum()), "abstained": int(episodes["abstained"].sum()),
           "watch_steps": watch, "watch_min_at_render_rate": watch / fps / 60.0}
    if log is None:
        return row | {"answered": np.nan, "timeouts": np.nan, "latency_median_s": np.nan, "watch_min_wall": np.nan}
    return row | {"answered": int(log["answered"].sum()), "timeouts": int((log["how"] == "timeout").sum()),
                  "latency_median_s": float(log["latency_s"].median()) if len(log) else np.nan,
                  "watch_min_wall": wall_watch_minutes(episodes, gate)}


def run_cost(out: Path) -> pd.DataFrame:
    """The cost table of a finished run folder (the --out of `qdp train`): one row per seed."""
    from qdp.tasks import get_card

    out = Path(out)
    record_path = out / "config.json"
    if not record_path.is_file():
        raise ConfigError(f"{out} holds no finished run (no config.json); give the --out folder of `qdp train`")
    record = json.loads(record_path.read_text())
    config, card = record["config"], get_card(record["config"]["task"])
    gate = card.return_gate if config["advice"]["return_gate"] is None else config["advice"]["return_gate"]
    fps = render_fps(card)
    rows = []
    for seed in config["seeds"]:
        folder = out / f"seed{seed}"
        episodes = pd.read_csv(folder / "episodes.csv")
        log = pd.read_csv(folder / LOG_NAME) if (folder / LOG_NAME).is_file() else None
        rows.append({"seed": seed, "advisor": config["advice"]["advisor"], "gate": config["advice"]["gate"],
                     **seed_cost(episodes, log, gate, fps)})
    return pd.DataFrame(rows)
