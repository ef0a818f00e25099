"""Per cell of a study still running: the seeds committed so far, advice per seed, its share of the steps with the
return gate open (the realized ask rate, against e.g. a rule's 7% target_rate), context switches, the training
return at the end (moving average of the last --window episodes' raw return, as qdp.study.runs.summary), and the
advised share of the steps of the last 10% of training episodes (what the report's training reading of the final
score averages: how much of it the expert flew, where the return gate was open to the end). A look at the cells,
not the report's final score (that reading, expert-normalised) and no comparison; docs/zoo.md quotes its output.
With --bins STEPS, also each method's ask rate per STEPS env steps of training (advice over all steps of the
episodes ending in the bin; median over seeds). With --seeds, instead one Markdown row per committed seed: episodes,
advised steps, the last advised episode, the mean raw return of the last 10 training episodes, the last
evaluation's mean (the agent alone) and the run's own clock in hours (over every session it ran in).

Usage: python scripts/lab/interim_cells.py [--study zoo] [--task pendulum] [--window 10] [--bins 4000] [--seeds]
"""

import argparse
import json
import subprocess
from pathlib import Path

import pandas as pd

from qdp import runfiles as files
from qdp.files import ROOT
from qdp.plugins import method_labels
from qdp.study.claims import training_tail
from qdp.study.runs import moving_average, read_episodes
from qdp.study.stats import monitoring_steps


def committed_logs(study: str, task: str) -> list[Path]:
    """The episodes.csv of every committed seed of the task (git ls-files: a running job's files are not)."""
    pattern = f"results/{study}/{task}/*/seed*/{files.EPISODES}"
    listed = subprocess.run(["git", "ls-files", "--", pattern], cwd=ROOT, capture_output=True, text=True, check=True)
    return [ROOT / line for line in listed.stdout.split()]


def per_seed(logs: list[Path], window: int) -> pd.DataFrame:
    """One row per (method, seed): advised steps, switches, the advised share of the last 10% of episodes' steps,
    the moving-average raw return at the last episode."""
    rows = []
    for log in logs:
        method, seed = log.parts[-3], int(log.parts[-2].removeprefix("seed"))
        run = read_episodes(log, method, seed).sort_values("episode")
        record = json.loads(log.with_name(files.RECORD).read_text())
        gate = record["config"]["advice"].get("return_gate")  # the run's I_R: its own, else its task card's
        gated = monitoring_steps(run, record["task_card"]["return_gate"] if gate is None else gate)
        tail = training_tail(run)
        rows.append({"method": method, "seed": seed, "advice": int(run["advice"].sum()),
                     "ask_rate": run["advice"].sum() / gated if gated else float("nan"),
                     "switches": int(run["switches"].sum()),
                     "tail_share": tail["advice"].sum() / tail["length"].sum(),
                     "final_return": moving_average(run["return_raw"].to_numpy(), window)[-1]})
    return pd.DataFrame(rows)


def seed_rows(logs: list[Path]) -> str:
    """The lab journal's table of committed cells, one Markdown row per (method, seed): methods by their labels,
    in the labels' order, seeds in order; a method without advice shows dashes."""
    labels = method_labels()
    lines = ["| method | seed | episodes | advised steps | last advised | train | eval | hours |",
             "|---|---|---|---|---|---|---|---|"]
    for log in sorted(logs, key=lambda log: (labels.get(log.parts[-3], log.parts[-3]),
                                             int(log.parts[-2].removeprefix("seed")))):
        method, seed = log.parts[-3], int(log.parts[-2].removeprefix("seed"))
        run = read_episodes(log, method, seed).sort_values("episode")
        evals = pd.read_csv(log.with_name(files.EVALS))
        advised = run[run["advice"] > 0]
        last = f"{int(advised['episode'].iloc[-1])}" if len(advised) else "—"
        total = f"{int(run['advice'].sum()):,}" if len(advised) else "—"
        lines.append(f"| {labels.get(method, method)} | {seed} | {len(run)} | {total} | {last} | "
                     f"{run['return_raw'].tail(10).mean():.0f} | {evals['return_raw_mean'].iloc[-1]:.0f} | "
                     f"{run['wall_time'].iloc[-1] / 3600:.2f} |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", default="zoo")
    parser.add_argument("--task", default="pendulum")
    parser.add_argument("--window", type=int, default=10)
    parser.add_argument("--bins", type=int, default=0, help="also the ask rate per this many env steps")
    parser.add_argument("--seeds", action="store_true", help="one Markdown row per committed seed instead")
    args = parser.parse_args()
    logs = committed_logs(args.study, args.task)
    if not logs:
        raise SystemExit(f"no committed cells under results/{args.study}/{args.task}/")
    if args.seeds:
        print(seed_rows(logs))
        return
    cells = per_seed(logs, args.window).groupby("method")

    def span(column: str) -> pd.Series:
        return cells[column].agg(lambda v: f"{v.min():.0f} … {v.max():.0f}")

    def rates(v: pd.Series) -> str:
        return f"{v.min():.1%} … {v.max():.1%}"

    print(pd.DataFrame({"seeds": cells["seed"].agg(lambda s: ",".join(map(str, sorted(s)))),
                        "advice per seed": span("advice"), "ask rate, gate open (range)": cells["ask_rate"].agg(rates),
                        "switches (median)": cells["switches"].median(),
                        "advised, last 10% (range)": cells["tail_share"].agg(rates),
                        "final return (median)": cells["final_return"].median().round(0),
                        "final return (range)": span("final_return")}).to_string())
    if args.bins:
        print(f"\nask rate per {args.bins} env steps (episodes by the step they end at), median over seeds:")
        print(binned_rates(logs, args.bins).to_string(float_format="{:.3f}".format))


def binned_rates(logs: list[Path], steps: int) -> pd.DataFrame:
    """Method (rows) x bin start (columns): advice over env steps of the episodes ending in each bin, median over
    the method's seeds."""
    rows = []
    for log in logs:
        run = read_episodes(log, log.parts[-3], 0)
        grouped = run.groupby((run["step"] - 1) // steps * steps)
        rates = grouped["advice"].sum() / grouped["length"].sum()
        rows += [{"method": log.parts[-3], "bin": int(b), "rate": r} for b, r in rates.items()]
    return pd.DataFrame(rows).groupby(["method", "bin"])["rate"].median().unstack("bin")


if __name__ == "__main__":
    main()
