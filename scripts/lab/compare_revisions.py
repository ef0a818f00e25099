"""Is this checkout's TD3 update faster than another revision's? Both timed in alternating subprocesses.

Usage: python scripts/lab/compare_revisions.py REV [REV2 ...] [--seeds E] [--dtype bfloat16] [--eager] [--rounds N]

Each revision (a git commit, or "." for the working tree) is checked out once into a git worktree under
/tmp/qdp-rev-<hash> and timed there by a fresh subprocess per round (Walker2d sizes, batch 256, 2 threads,
`td3.compile` unless --eager, random data); the revisions take turns, so a drift of the machine's speed
hits them alike (rounds still spread widely: use 5 or more). Each subprocess also prints the
checksum of its parameters after the warm-up updates: equal checksums mean the revisions computed the
same numbers. Prints the median ms per update and the range over rounds.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

WORKER = """
import json, statistics, sys, time
import torch
from qdp.config import make_config
try:
    from qdp.engine.update import TD3Learner
except ImportError:  # revisions before the engine/study subpackages (2026-12-16)
    from qdp.update import TD3Learner
E, dtype, compile, threads = {seeds}, {dtype!r}, {compile}, {threads}
torch.set_num_threads(threads)
torch.manual_seed(0)
B, obs_dim, act_dim = 256, 17, 6
learner = TD3Learner(make_config({{"method": "td3", "seeds": tuple(range(E)), "td3.hidden_dtype": dtype,
                                   "td3.compile": compile}}), obs_dim, act_dim, torch.device("cpu"))
batch = (torch.randn(E, B, obs_dim), torch.rand(E, B, act_dim) * 2 - 1, torch.randn(E, B),
         torch.randn(E, B, obs_dim), torch.zeros(E, B))
noise = torch.randn(E, B, act_dim) * 0.2
for _ in range(6):
    learner.update(batch, noise)
checksum = sum(float(p.double().sum()) for p in list(learner.actor.parameters()) + list(learner.critic.parameters()))
times = []
for _ in range(5):
    t = time.perf_counter()
    for _ in range(20):
        learner.update(batch, noise)
    times.append((time.perf_counter() - t) / 20 * 1e3)
print(json.dumps({{"ms": statistics.median(times), "checksum": checksum}}))
"""


def worktree(rev: str) -> Path:
    """A checkout of `rev` ("." = this working tree)."""
    if rev == ".":
        return ROOT
    commit = subprocess.run(["git", "rev-parse", rev], cwd=ROOT, capture_output=True, text=True,
                            check=True).stdout.strip()
    path = Path(f"/tmp/qdp-rev-{commit[:12]}")
    if not path.exists():
        subprocess.run(["git", "worktree", "add", "--detach", str(path), commit], cwd=ROOT, check=True,
                       capture_output=True)
    return path


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("revs", nargs="+", help='git revisions; "." is the working tree (compared against them)')
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--dtype", default="bfloat16")
    parser.add_argument("--eager", action="store_true", help="time the eager update instead of td3.compile")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    revs = args.revs if "." in args.revs else [*args.revs, "."]
    trees = {rev: worktree(rev) for rev in revs}
    code = WORKER.format(seeds=args.seeds, dtype=args.dtype, compile=not args.eager, threads=args.threads)
    results = {rev: [] for rev in revs}
    checksums = {}
    for _ in range(args.rounds):
        for rev, tree in trees.items():
            out = subprocess.run([sys.executable, "-c", code], cwd=tree, capture_output=True, text=True,
                                 env=dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS=str(args.threads)))
            if out.returncode != 0:
                raise SystemExit(f"{rev}: {out.stderr[-2000:]}")
            result = json.loads(out.stdout.strip().splitlines()[-1])
            results[rev].append(result["ms"])
            checksums[rev] = result["checksum"]
    print(f"E={args.seeds} {args.dtype} {'eager' if args.eager else 'compiled'}, {args.threads} threads, "
          f"{args.rounds} rounds")
    base = statistics.median(results["."])
    for rev in revs:
        ms = statistics.median(results[rev])
        print(f"{rev:14s} {ms:7.2f} ms per update (rounds {min(results[rev]):.2f}-{max(results[rev]):.2f}, "
              f"x{ms / base:.2f} of the working tree's)  checksum {checksums[rev]!r}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
