"""The engine's rate when the cores are shared (docs/performance.md, "Shared cores"; issue 14 item 4).

Usage: python scripts/lab/measure_sharing.py [--task walker2d] [--seeds 3] [--busy 0 1 3] [--threads 1 2]
                                          [--policies default passive]
For each wait policy, thread count and number of busy processes (single-thread Python spin loops, the
stand-in for other users' jobs), one fresh `qdp.bench.workers` engine worker on the default path times
`--repeats` windows after a warm-up (compiling included in the warm-up); the table gives the median env
steps/s and its fraction of the same setting's rate alone. `passive` sets OMP_WAIT_POLICY=PASSIVE
(OpenMP's idle threads sleep instead of spinning). Run it on an otherwise idle machine.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

SPIN = "while True: pass"


def engine_rate(task: str, seeds: int, threads: int, policy: str, warm: int, measure: int, repeats: int) -> float:
    spec = {"kind": "engine", "task": task, "seeds": seeds, "warm": warm, "measure": measure, "repeats": repeats,
            "threads": threads, "device": "cpu", "method": "td3", "dtype": "bfloat16", "compile": True}
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    env.pop("OMP_WAIT_POLICY", None)
    if policy == "passive":
        env["OMP_WAIT_POLICY"] = "PASSIVE"
    out = subprocess.run([sys.executable, "-m", "qdp.bench.workers", json.dumps(spec)], capture_output=True, text=True,
                         env=env, timeout=1800)
    if out.returncode != 0:
        raise RuntimeError(out.stderr[-2000:])
    return statistics.median(json.loads(out.stdout.strip().splitlines()[-1])["steps_per_s"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="walker2d")
    parser.add_argument("--seeds", type=int, default=3, help="E (the default profile's seed group)")
    parser.add_argument("--busy", type=int, nargs="+", default=[0, 1, 3])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--policies", nargs="+", default=["default", "passive"], choices=["default", "passive"])
    parser.add_argument("--warm", type=int, default=300)
    parser.add_argument("--measure", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    rows = []
    for policy in args.policies:
        for threads in args.threads:
            alone = None
            for busy in args.busy:
                spinners = [subprocess.Popen([sys.executable, "-c", SPIN]) for _ in range(busy)]
                try:
                    rate = engine_rate(args.task, args.seeds, threads, policy, args.warm, args.measure, args.repeats)
                finally:
                    for p in spinners:
                        p.kill()
                        p.wait()
                alone = rate if busy == 0 else alone
                share = f"{rate / alone:.2f}" if alone else "-"
                rows.append((policy, threads, busy, rate, share))
                print(f"  {policy} threads {threads} beside {busy} busy: {rate:.0f} env steps/s", file=sys.stderr,
                      flush=True)
    print(f"task {args.task}, E={args.seeds}, default path (compiled, bfloat16), {os.cpu_count()} cores")
    print(f"{'wait policy':12s} {'threads':>7s} {'busy':>5s} {'env steps/s':>12s} {'of alone':>9s}")
    for policy, threads, busy, rate, share in rows:
        print(f"{policy:12s} {threads:7d} {busy:5d} {rate:12.0f} {share:>9s}")


if __name__ == "__main__":
    main()
