"""The `qdp bench` command: the engine rows and the SB3 runs between them, each row's ratio against the SB3 runs
just before and after it, the roofline, the table and its JSON; `--whole-process` times whole processes."""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time

from qdp.bench.roofline import matmul_gflops, update_flops
from qdp.bench.workers import run_worker

VARIANTS = (("float32", False, ""), ("float32", True, " comp"), ("bfloat16", False, " bf16"),
            ("bfloat16", True, " bf16 comp"))
"""(td3.hidden_dtype, td3.compile, label suffix) of the engine rows."""


SB3_EVERY = 3
"""SB3 runs before the first engine row, after every SB3_EVERY engine rows and after the last."""


def schedule(n_rows: int, every: int = SB3_EVERY) -> list[int | None]:
    """The order of the runs: None for an SB3 run, i for engine row i."""
    order: list[int | None] = [None]
    for i in range(n_rows):
        order.append(i)
        if (i + 1) % every == 0 or i == n_rows - 1:
            order.append(None)
    return order


def bracket(order: list[int | None]) -> list[tuple[int, int]]:
    """For each engine row of a `schedule`, the indices of the SB3 runs just before and just after it."""
    pairs, seen = {}, -1
    for run in order:
        if run is None:
            seen += 1
        else:
            pairs[run] = seen
    return [(before, before + 1) for _, before in sorted(pairs.items())]


SB3_WHOLE = "import sys; from qdp.bench.workers import sb3_td3; s, n = int(sys.argv[1]), int(sys.argv[2]); " \
    "sb3_td3(sys.argv[3], buffer_size=s, learning_starts=n).learn(total_timesteps=s)"
"""Stable-Baselines3's TD3 with this engine's hyper-parameters, as one whole process (imports included)."""


def whole_process_commands(task: str, steps: int, seeds: list[int], eager: bool) -> list[tuple[str, int, list[str]]]:
    """(label, env steps of the run, argv) of each row of `qdp bench --whole-process`, in the order they run.

    SB3 runs first and last; every engine row is a plain `qdp train` (the default path unless `eager`),
    with evaluation off (one final episode), like SB3, which evaluates nothing.
    """
    from qdp.tasks import get_card

    starts = int(2.0 * get_card(task).max_episode_steps)  # td3.learning_starts_episodes' default
    sb3 = ("SB3 TD3", steps, [sys.executable, "-c", SB3_WHOLE, str(steps), str(starts), task])
    paths = [("", [])] + ([(" eager", ["td3.compile=false", "td3.hidden_dtype=float32"])] if eager else [])
    rows = [sb3]
    for tag, sets in paths:
        for e in seeds:
            argv = [sys.executable, "-m", "qdp.cli", "train", "--task", task, "--method", "td3", "--seeds",
                    *map(str, range(e)), "--total-steps", str(steps), "--out", "{out}", "--force",
                    "--set", "eval_every=0", "eval_episodes=1", *sets]
            rows.append((f"qdp E={e}{tag}", e * steps, argv))
    return rows + [sb3]


def whole_process(args) -> int:
    """Wall time of whole processes (start-up, compiling and evaluation included): `qdp train` vs SB3's TD3."""
    import tempfile

    rows = whole_process_commands(args.task, args.steps, args.seeds, args.eager)
    results = []
    for label, env_steps, argv in rows:
        with tempfile.TemporaryDirectory() as out:
            argv = [a.replace("{out}", out) for a in argv]
            t = time.perf_counter()
            run = subprocess.run(argv, capture_output=True, text=True, timeout=7200)
            wall = time.perf_counter() - t
        if run.returncode != 0:
            raise RuntimeError(f"{label} failed:\n{run.stderr[-2000:]}")
        results.append({"run": label, "env_steps": env_steps, "wall_s": wall, "steps_per_s": env_steps / wall})
        print(f"  {label}: {wall:.1f} s, {env_steps / wall:.0f} env steps/s", file=sys.stderr, flush=True)
    sb3 = statistics.mean([results[0]["steps_per_s"], results[-1]["steps_per_s"]])
    print(f"task {args.task}, {args.steps} steps per seed, whole processes; SB3 before/after: "
          f"{results[0]['steps_per_s']:.0f} / {results[-1]['steps_per_s']:.0f} env steps/s")
    print(f"{'run':18s} {'wall s':>8s} {'env steps/s':>12s} {'x SB3':>7s}")
    for row in results:
        row["ratio_to_sb3"] = row["steps_per_s"] / sb3
        print(f"{row['run']:18s} {row['wall_s']:8.1f} {row['steps_per_s']:12.0f} {row['ratio_to_sb3']:7.2f}")
    if args.json:
        from pathlib import Path

        from qdp.files import write_json

        write_json(Path(args.json), {"task": args.task, "steps": args.steps, "rows": results})
    return 0


def main(args) -> int:
    from qdp.tasks import env_dims, get_card

    if getattr(args, "whole_process", False):
        return whole_process(args)

    threads = os.cpu_count() or 1
    # steps per seed; runs with E seeds measure measure // E steps so each run does similar work.
    # One process per row (its own peak memory and thread setting) timing `repeats` windows after warm-up.
    # This machine's speed drifts by up to a third within minutes, so SB3 runs again after every few
    # engine rows and each row is compared with the SB3 runs just before and after it.
    warm, measure, repeats = (100, 400, 3) if args.quick else (300, 2400, 5)
    variants = [v for v in VARIANTS if not (args.quick and v[2] == " bf16")]
    obs_dim, act_dim = env_dims(get_card(args.task))
    flops = update_flops(obs_dim, act_dim, 256, 256, 2)
    gflops = matmul_gflops(threads)
    gflops_bf16 = matmul_gflops(threads, dtype="bfloat16")
    roofline = gflops * 1e9 / flops
    engine = [(f"qdp E={e}{tag}", {"kind": "engine", "seeds": e, "dtype": dtype, "compile": compile})
              for dtype, compile, tag in variants for e in args.seeds]
    common = {"task": args.task, "warm": warm, "repeats": repeats, "threads": threads, "device": args.device,
              "method": "td3"}

    def measure_row(label, spec):
        spec = common | spec | {"measure": max(50, measure // spec.get("seeds", 1))}
        result = run_worker(spec)
        print(f"  measured {label}: {statistics.median(result['steps_per_s']):.0f} steps/s", file=sys.stderr,
              flush=True)
        return result

    order = schedule(len(engine))
    sb3, results = [], {}
    for run in order:
        if run is None:
            sb3.append(measure_row("SB3 TD3", {"kind": "sb3"}))
        else:
            label, spec = engine[run]
            results[label] = measure_row(label, spec)
    sb3_medians = [statistics.median(r["steps_per_s"]) for r in sb3]
    all_sb3 = [x for r in sb3 for x in r["steps_per_s"]]
    rows = [{"run": "SB3 TD3", "steps_per_s": statistics.median(all_sb3), "sb3_steps_per_s": statistics.median(all_sb3),
             "updates_per_s_per_seed": statistics.median(all_sb3),
             "peak_rss_mib": max(r["peak_rss_mib"] for r in sb3), "windows": [r["steps_per_s"] for r in sb3]}]
    for (label, r), (before, after) in zip(results.items(), bracket(order)):
        local = statistics.median(sb3[before]["steps_per_s"] + sb3[after]["steps_per_s"])
        rows.append({"run": label, "steps_per_s": statistics.median(r["steps_per_s"]), "sb3_steps_per_s": local,
                     "updates_per_s_per_seed": statistics.median(r["updates_per_s_per_seed"]),
                     "peak_rss_mib": r["peak_rss_mib"], "windows": [r["steps_per_s"]]})
    print(f"task {args.task}, obs {obs_dim}, act {act_dim}, 2x256 nets, batch 256, {threads} threads, "
          f"device {args.device}")
    print(f"float32 matmul {gflops:.0f} GFLOP/s; {flops / 1e9:.3f} GFLOP per update -> roofline {roofline:.0f} "
          f"updates/s per process; bfloat16 matmul {gflops_bf16:.0f} GFLOP/s -> roofline "
          f"{gflops_bf16 * 1e9 / flops:.0f} (if every product were bfloat16)")
    print(f"SB3 TD3 runs, in order: {', '.join(f'{m:.0f}' for m in sb3_medians)} steps/s; each row's x SB3 is "
          f"against the SB3 runs just before and after it")
    print(f"{'run':18s} {'steps/s':>9s} {'SB3 near':>9s} {'x SB3':>7s} {'updates/s/seed':>15s} {'roofline':>9s} "
          f"{'peak MiB':>9s}")
    for row in rows:
        frac = row["steps_per_s"] / roofline
        row |= {"ratio_to_sb3": row["steps_per_s"] / row["sb3_steps_per_s"], "roofline_fraction": frac}
        print(f"{row['run']:18s} {row['steps_per_s']:9.0f} {row['sb3_steps_per_s']:9.0f} {row['ratio_to_sb3']:7.2f} "
              f"{row['updates_per_s_per_seed']:15.0f} {frac:9.2f} {row['peak_rss_mib']:9.0f}")
    if args.json:
        from pathlib import Path

        from qdp.files import write_json

        write_json(Path(args.json), {"task": args.task, "threads": threads, "matmul_gflops": gflops,
                                     "matmul_gflops_bf16": gflops_bf16,
                                     "flops_per_update": flops, "roofline_updates_per_s": roofline, "rows": rows,
                                     "sb3_runs": sb3_medians, "warm": warm, "measure": measure})
    return 0
