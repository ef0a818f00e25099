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

from qdp import runfiles as files
from qdp.config import upgrade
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


SHOWN = ("answer", "accepted", "declined", "timeout", "closed", "stopped", "banner")
"""The advice log's rows that were a prompt shown to the person (qdp.engine.advice.log HOW)."""


def seed_cost(episodes: pd.DataFrame, log: pd.DataFrame | None, gate: float, fps: float) -> dict:
    """One seed's cost; `log` is its advice_log.csv (a human or replayed run) or None (a simulated advisor).

    With a log, the person's side is the log's, the episode not finished yet included (so the table agrees with
    itself before the first episode ends; `prompts_unfinished` says how many prompts fall after the last finished
    episode): prompts shown, and of them answered / accepted (the agent's proposal: not advice) / declined /
    timed out; `paced`: the rule's prompts the pacing policy did not show; take-over steps and take-overs (runs of
    consecutive take-over steps); the median latency of the prompts a person ended. Episodes, advice and watch time
    are of finished episodes."""
    episodes = episodes.sort_values("episode")
    watch = monitoring_steps(episodes, gate) if len(episodes) else 0
    row = {"episodes": len(episodes), "prompts": int(episodes["queries"].sum()),
           "advised": int(episodes["advice"].sum()), "abstained": int(episodes["abstained"].sum()),
           "watch_steps": watch, "watch_min_at_render_rate": watch / fps / 60.0}
    person = ("answered", "accepted", "declined", "timeouts", "paced", "takeover_steps", "takeovers",
              "latency_median_s", "watch_min_wall", "prompts_unfinished")
    if log is None:
        return row | dict.fromkeys(person, np.nan)
    last = int(episodes["step"].max()) if len(episodes) else 0
    how = log["how"].astype(str)
    shown, takeover = log[how.isin(SHOWN)], log[how == "takeover"]
    ended = shown[shown["how"].isin(("answer", "accepted", "declined"))]
    runs = int((np.diff(takeover["step"].to_numpy(), prepend=-1) != 1).sum()) if len(takeover) else 0
    return row | {"prompts": len(shown), "prompts_unfinished": int((shown["step"] > last).sum()),
                  "answered": int((how == "answer").sum()), "accepted": int((how == "accepted").sum()),
                  "declined": int((how == "declined").sum()), "timeouts": int((how == "timeout").sum()),
                  "paced": int((how == "paced").sum()), "takeover_steps": len(takeover), "takeovers": runs,
                  "latency_median_s": float(ended["latency_s"].median()) if len(ended) else np.nan,
                  "watch_min_wall": wall_watch_minutes(episodes, gate) if len(episodes) else 0.0}


def _record(path: Path) -> dict:
    try:
        return upgrade(json.loads(path.read_text())["config"])
    except (OSError, ValueError, KeyError, TypeError):
        raise ConfigError(f"{path} is not a run record (malformed or unreadable); it is written by `qdp train`") \
            from None


def _seed_folders(out: Path) -> list[tuple[Path, dict, str]]:
    """(seed folder, its run's config, "finished" or "in progress") for every seed of every seed group in `out`:
    the published `seed<k>/` (each holds its own config.json) and those of runs still in their work folder."""
    found = [(record.parent, _record(record), "finished") for record in sorted(out.glob(f"seed*/{files.RECORD}"))]
    for work in sorted(out.glob(f"{files.WORK_PREFIX}*")):
        if (work / files.RECORD).is_file():
            config = _record(work / files.RECORD)
            found += [(files.seed_dir(work, seed), config, "in progress") for seed in config["seeds"]]
    return found


def run_cost(out: Path) -> pd.DataFrame:
    """The cost table of a run folder (the --out of `qdp train`): one row per seed of every seed group in it,
    finished or still training (its work folder's logs: the episodes finished so far)."""
    from qdp.engine.runlog import EPISODE_COLUMNS
    from qdp.tasks import get_card

    out = Path(out)
    # the run's own record (its last seed group's): malformed is an error; a seed it names without a folder a warning
    expected = _record(out / files.RECORD)["seeds"] if (out / files.RECORD).exists() else []
    folders = _seed_folders(out)
    if not folders:
        raise ConfigError(f"{out} holds no run, finished or in progress (no seed<k>/config.json, no .partial-s*/"
                          "config.json); give the --out folder of `qdp train`")
    missing = sorted(set(expected) - {int(folder.name.removeprefix("seed")) for folder, _, _ in folders})
    if missing:
        import sys

        print(f"qdp cost: warning: {out}/config.json names seed(s) {', '.join(map(str, missing))}, which have no "
              f"seed folder (finished or in progress); the table has the others", file=sys.stderr)
    rows = []
    for folder, config, state in folders:
        card = get_card(config["task"])
        gate = card.return_gate if config["advice"]["return_gate"] is None else config["advice"]["return_gate"]
        path = folder / files.EPISODES
        if path.is_file():
            episodes = pd.read_csv(path)
        elif state == "in progress":  # no episode logged yet
            episodes = pd.DataFrame(columns=EPISODE_COLUMNS)
        else:
            raise ConfigError(f"{path} is missing: {folder} is not a whole published run")
        log = pd.read_csv(folder / files.ADVICE_LOG) if (folder / files.ADVICE_LOG).is_file() else None
        rows.append({"seed": int(folder.name.removeprefix("seed")), "state": state,
                     "advisor": config["advice"]["advisor"], "query_rule": config["advice"]["query_rule"],
                     **seed_cost(episodes, log, gate, render_fps(card))})
    return pd.DataFrame(rows).sort_values(["state", "seed"], kind="stable").reset_index(drop=True)
