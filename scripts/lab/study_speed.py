"""Seed-steps per second of a study's training job shape on this machine (issue 29 item 3).

Each setting runs ``qdp train`` (LunarLander QDP-HRL by default, the shipped expert) for a fixed wall time in a
fresh subprocess, then reads the per-seed ``episodes.csv`` of the unfinished run: the rate is the env steps
done between the end of the warm-up (``--warm`` s of wall time: start-up, compiling, the first episodes
without updates) and the run's last logged episode, divided by that wall time, times the seeds of the job.
A "2 jobs" setting starts two identical jobs at once (other seeds) and sums their rates: the machine's
throughput when the DAG runs two jobs side by side. Nothing else should run meanwhile.

    python scripts/lab/study_speed.py --seconds 100 --out runs/speed      # the table of docs/performance.md

With ``--revs REV ...`` each setting runs at each git revision too ("." = this working tree, always included),
each in its own worktree (compare_revisions.py's), the revisions taking turns for ``--rounds`` rounds so that a
drift of the machine's speed hits them alike; it prints each revision's median and its ratio to the working tree's
(issue 30: the default QDP path's per-step cost before and after the query-rule zoo):

    python scripts/lab/study_speed.py --revs 29ff5e1^ --rounds 3 "E=1 comp"
"""

import argparse
import csv
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

from compare_revisions import worktree

from qdp import runfiles as files

SETTINGS = {  # name -> (seeds per job, compiled?, threads per job, jobs side by side)
    "E=1 eager": (1, False, 1, 1),
    "E=1 comp": (1, True, 1, 1),
    "E=2 eager": (2, False, 1, 1),
    "E=2 comp": (2, True, 1, 1),
    "E=5 eager": (5, False, 1, 1),
    "E=5 comp": (5, True, 1, 1),
}


def start(task, method, seeds, compiled, threads, out, steps, tree=None):
    """`qdp train` in a subprocess; with `tree`, that checkout's code (its qdp first on the path)."""
    cmd = [sys.executable, "-m", "qdp.cli", "train", "--task", task, "--method", method,
           "--seeds", *map(str, seeds), "--total-steps", str(steps), "--out", str(out), "--force",
           "--checkpoint-every", str(10 * steps),
           "--set", f"threads={threads}", "eval_every=0", "td3.hidden_dtype=float32",
           f"td3.compile={'true' if compiled else 'false'}"]
    env = dict(os.environ, PYTHONPATH=str(tree)) if tree else None
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=open(out.with_suffix(".log"), "w"), env=env,
                            cwd=tree)


def rate(out, warm):
    """Env steps per second per seed after the warm-up, the median over the job's seeds, and the seeds."""
    rates = []
    for log in sorted(out.glob(f"{files.WORK_PREFIX}*/seed*/{files.EPISODES}")):
        rows = [(int(r["step"]), float(r["wall_time"])) for r in csv.DictReader(open(log))]
        after = [(s, w) for s, w in rows if w >= warm]
        if len(after) < 2:
            return float("nan"), 0
        (s0, w0), (s1, w1) = after[0], after[-1]
        rates.append((s1 - s0) / (w1 - w0))
    rates.sort()
    return (rates[len(rates) // 2] if rates else float("nan")), len(rates)


def measure(name, args, tree=None):
    per_job, compiled, threads, jobs = SETTINGS[name] if name in SETTINGS else parse(name)
    outs, procs = [], []
    for j in range(jobs):
        tag = "" if tree is None else f"_{tree.name}"  # a revision's runs and logs apart from the others'
        out = (args.out / f"{name.replace(' ', '_').replace('=', '')}{tag}_job{j}").resolve()
        shutil.rmtree(out, ignore_errors=True)
        out.parent.mkdir(parents=True, exist_ok=True)
        seeds = list(range(j * per_job, (j + 1) * per_job))
        procs.append(start(args.task, args.method, seeds, compiled, threads, out, args.steps, tree))
        outs.append(out)
    time.sleep(args.seconds)
    for p in procs:
        p.terminate()
    for p in procs:
        p.wait()
    per_seed = [rate(out, args.warm) for out in outs]
    total = sum(r * n for r, n in per_seed)
    return per_seed, total


def parse(name):
    """'E=n comp|eager tT xJ': n seeds per job, T threads per job, J jobs side by side."""
    words = name.split()
    per_job = int(words[0].split("=")[1])
    compiled = words[1] == "comp"
    threads = next((int(w[1:]) for w in words if w.startswith("t")), 1)
    jobs = next((int(w[1:]) for w in words if w.startswith("x")), 1)
    return per_job, compiled, threads, jobs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="lunarlander")
    ap.add_argument("--method", default="qdp-hrl")
    ap.add_argument("--seconds", type=float, default=100, help="wall time of each setting")
    ap.add_argument("--warm", type=float, default=30, help="seconds of each run left out (start-up, compiling)")
    ap.add_argument("--steps", type=int, default=1_000_000, help="--total-steps (never reached)")
    ap.add_argument("--out", type=Path, default=Path("runs/speed"))
    ap.add_argument("--revs", nargs="*", default=[], help='git revisions to time against the working tree (".")')
    ap.add_argument("--rounds", type=int, default=3, help="rounds of the revisions taking turns (with --revs)")
    ap.add_argument("settings", nargs="*", default=list(SETTINGS),
                    help="names of SETTINGS, or 'E=n comp|eager [tT] [xJ]' (T threads per job, J jobs side by side)")
    args = ap.parse_args()
    print(f"{args.task} {args.method}, {args.seconds:.0f} s a setting, rate after {args.warm:.0f} s; "
          f"{os.cpu_count()} CPUs; {time.strftime('%Y-%m-%d %H:%M')}", flush=True)
    if args.revs:
        return compare(args)
    print(f"{'setting':<22} {'steps/s per seed (each job)':>28} {'seed-steps/s (machine)':>24}", flush=True)
    for name in args.settings:
        per_seed, total = measure(name, args)
        jobs = ", ".join(f"{r:.1f}" for r, _ in per_seed)
        print(f"{name:<22} {jobs:>28} {total:>24.1f}", flush=True)


def compare(args):
    """Each setting at each revision, the revisions taking turns; medians over rounds and ratios to '.'."""
    revs = [*dict.fromkeys([*args.revs, "."])]
    trees = {rev: worktree(rev) for rev in revs}
    totals = {(rev, name): [] for rev in revs for name in args.settings}
    for round_ in range(args.rounds):
        for name in args.settings:
            for rev, tree in trees.items():
                _, total = measure(name, args, tree)
                totals[rev, name].append(total)
                print(f"round {round_ + 1}: {rev:<12} {name:<22} {total:8.1f} seed-steps/s", flush=True)
    for name in args.settings:
        base = statistics.median(totals[".", name])
        for rev in revs:
            got = totals[rev, name]
            print(f"{name:<22} {rev:<12} median {statistics.median(got):7.1f} seed-steps/s (rounds "
                  f"{min(got):.1f}-{max(got):.1f}), x{statistics.median(got) / base:.3f} of the working tree's")


if __name__ == "__main__":
    main()
