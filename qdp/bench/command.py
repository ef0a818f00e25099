"""The `qdp bench` command: the engine rows and the SB3 runs between them, each row's ratio against the SB3 runs
just before and after it, the roofline, the table and its JSON; `--whole-process` times whole processes."""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time

from qdp.bench.roofline import roofline, update_flops
from qdp.bench.workers import run_worker
from qdp.errors import ConfigError
from qdp.provenance import cpu_description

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


SB3_WHOLE = "import sys, torch; from qdp.bench.workers import sb3_td3; s, n = int(sys.argv[1]), int(sys.argv[2]); " \
    "torch.set_num_threads(int(sys.argv[4])); sb3_td3(sys.argv[3], buffer_size=s, learning_starts=n)" \
    ".learn(total_timesteps=s)"
"""Stable-Baselines3's TD3 with this engine's hyper-parameters, as one whole process (imports included)."""


def whole_process_commands(task: str, steps: int, seeds: list[int], eager: bool,
                           threads: int = 1) -> list[tuple[str, int, list[str]]]:
    """(label, env steps of the run, argv) of each row of `qdp bench --whole-process`, in the order they run.

    SB3 runs first and last; every engine row is a plain `qdp train` (the default path unless `eager`),
    with evaluation off (one final episode), like SB3, which evaluates nothing. Every row runs on `threads`.
    """
    from qdp.tasks import get_card

    starts = int(2.0 * get_card(task).max_episode_steps)  # td3.learning_starts_episodes' default
    sb3 = ("SB3 TD3", steps, [sys.executable, "-c", SB3_WHOLE, str(steps), str(starts), task, str(threads)])
    paths = [("", [])] + ([(" eager", ["td3.compile=false", "td3.hidden_dtype=float32"])] if eager else [])
    rows = [sb3]
    for tag, sets in paths:
        for e in seeds:
            argv = [sys.executable, "-m", "qdp.cli", "train", "--task", task, "--method", "td3", "--seeds",
                    *map(str, range(e)), "--total-steps", str(steps), "--out", "{out}", "--force",
                    "--set", "eval_every=0", "eval_episodes=1", f"threads={threads}", *sets]
            rows.append((f"qdp E={e}{tag}", e * steps, argv))
    return rows + [sb3]


def whole_process(args) -> int:
    """Wall time of whole processes (start-up, compiling and evaluation included): `qdp train` vs SB3's TD3."""
    import tempfile

    threads = getattr(args, "threads", None) or os.cpu_count() or 1
    rows = whole_process_commands(args.task, args.steps, args.seeds, args.eager, threads)
    results = []
    for label, env_steps, argv in rows:
        with tempfile.TemporaryDirectory() as out:
            argv = [a.replace("{out}", out) for a in argv]
            t = time.perf_counter()
            run = subprocess.run(argv, capture_output=True, text=True, timeout=7200)
            wall = time.perf_counter() - t
        if run.returncode != 0:  # its own one-line error (a `qdp: error:` line), not a traceback of ours
            lines = [line for line in run.stderr.splitlines() if line.strip()]
            raise ConfigError(f"bench row '{label}' failed (exit {run.returncode}): "
                              f"{lines[-1] if lines else 'no message'}")
        results.append({"run": label, "env_steps": env_steps, "wall_s": wall, "steps_per_s": env_steps / wall})
        print(f"  {label}: {wall:.1f} s, {env_steps / wall:.0f} env steps/s", file=sys.stderr, flush=True)
    sb3 = statistics.mean([results[0]["steps_per_s"], results[-1]["steps_per_s"]])
    print(f"task {args.task}, {args.steps} steps per seed, whole processes on {threads} threads; SB3 before/after: "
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


def row_label(method: str, seeds: int, tag: str) -> str:
    """'qdp E=8 bf16 comp' for TD3 (the rows' names before `--method`), 'qdp-hrl E=8 bf16 comp' for another method."""
    return f"{'qdp' if method == 'td3' else method} E={seeds}{tag}"


def main(args) -> int:
    from qdp.config import make_config
    from qdp.tasks import env_dims, get_card

    if getattr(args, "whole_process", False):
        return whole_process(args)

    threads = getattr(args, "threads", None) or os.cpu_count() or 1
    methods = getattr(args, "method", None) or ["td3"]
    # steps per seed; runs with E seeds measure measure // E steps so each run does similar work.
    # One process per row (its own peak memory and thread setting) timing `repeats` windows after warm-up.
    # This machine's speed drifts by up to a third within minutes, so SB3 runs again after every few
    # engine rows and each row is compared with the SB3 runs just before and after it.
    warm, measure, repeats = (100, 400, 3) if args.quick else (300, 2400, 5)
    variants = [v for v in VARIANTS if not (args.quick and v[2] == " bf16")]
    obs_dim, act_dim = env_dims(get_card(args.task))

    def flops(method, part="all"):  # per seed-update, with QDP-HRL's advantage loss where the method has it
        advice = make_config({"method": method}).advice
        return update_flops(obs_dim, act_dim, 256, 256, 2, advice.advantage_critics if advice.advantage_loss else
                            None, part)

    def row_roofline(method, dtype, gflops):  # gflops: {dtype: GFLOP/s} measured beside the row
        return roofline(flops(method), flops(method, "hidden"), gflops["float32"], gflops["bfloat16"], dtype)

    engine = [(row_label(method, e, tag), {"kind": "engine", "seeds": e, "dtype": dtype, "compile": compile,
                                           "method": method})
              for method in methods for dtype, compile, tag in variants for e in args.seeds]
    common = {"task": args.task, "warm": warm, "repeats": repeats, "threads": threads, "device": args.device,
              "method": "td3"}

    def measure_row(label, spec):
        spec = common | spec | {"measure": max(50, measure // spec.get("seeds", 1))}
        result = run_worker(spec)
        print(f"  measured {label}: {statistics.median(result['steps_per_s']):.0f} steps/s on "
              f"{result['threads']} threads", file=sys.stderr, flush=True)
        return result

    order = schedule(len(engine))
    sb3, results = [], {}
    for run in order:
        if run is None:
            sb3.append(measure_row("SB3 TD3", {"kind": "sb3"}))
        else:
            label, spec = engine[run]
            results[label] = (spec, measure_row(label, spec))
    sb3_medians = [statistics.median(r["steps_per_s"]) for r in sb3]
    all_sb3 = [x for r in sb3 for x in r["steps_per_s"]]
    sb3_rate = statistics.median(all_sb3)
    # the matmul rates, measured in each SB3 run's process: a row's roofline is the median of those just around it
    rates = {d: [r["matmul_gflops"][d] for r in sb3] for d in ("float32", "bfloat16")}
    native = None not in rates["bfloat16"]
    if not native:  # no native bf16: every row ran float32, whose rate stands in (never used)
        rates["bfloat16"] = rates["float32"]
    overall = {d: statistics.median(v) for d, v in rates.items()}
    rows = [{"run": "SB3 TD3", "method": "td3", "threads": threads, "steps_per_s": sb3_rate,
             "sb3_steps_per_s": sb3_rate, "updates_per_s_per_seed": sb3_rate, "dtype": "float32",
             "matmul_gflops": overall, "roofline_updates_per_s": row_roofline("td3", "float32", overall),
             "peak_rss_mib": max(r["peak_rss_mib"] for r in sb3), "windows": [r["steps_per_s"] for r in sb3]}]
    for (label, (spec, r)), (before, after) in zip(results.items(), bracket(order)):
        local = statistics.median(sb3[before]["steps_per_s"] + sb3[after]["steps_per_s"])
        near = {d: statistics.median([v[before], v[after]]) for d, v in rates.items()}
        # the roofline of the precision the row ran in (a bf16 row on a CPU without bf16 runs float32)
        rows.append({"run": label, "method": spec["method"], "threads": r["threads"], "dtype": r["dtype"],
                     "steps_per_s": statistics.median(r["steps_per_s"]), "sb3_steps_per_s": local,
                     "updates_per_s_per_seed": statistics.median(r["updates_per_s_per_seed"]),
                     "matmul_gflops": near, "roofline_updates_per_s": row_roofline(spec["method"], r["dtype"], near),
                     "peak_rss_mib": r["peak_rss_mib"], "windows": [r["steps_per_s"]]})
    f32, mixed = row_roofline("td3", "float32", overall), row_roofline("td3", "bfloat16", overall)
    print(f"task {args.task}, obs {obs_dim}, act {act_dim}, 2x256 nets, batch 256, every row on {threads} "
          f"threads, device {args.device}; {cpu_description()}, {time.strftime('%Y-%m-%d %H:%M')}")
    bf16 = ", ".join(f"{g:.0f}" for g in rates["bfloat16"]) if native else "not native here (bf16 rows run float32)"
    print(f"matmul float32 {', '.join(f'{g:.0f}' for g in rates['float32'])} GFLOP/s, bfloat16 {bf16} "
          f"(in each SB3 run); TD3 {flops('td3') / 1e9:.3f} GFLOP "
          f"per update ({flops('td3', 'hidden') / flops('td3'):.0%} hidden x hidden) -> roofline {f32:.0f} "
          f"seed-updates/s in float32, {mixed:.0f} in the default mix (hidden products bfloat16), at the medians")
    print(f"SB3 TD3 runs, in order: {', '.join(f'{m:.0f}' for m in sb3_medians)} steps/s; each row's x SB3 and "
          f"roofline are against the SB3 runs just before and after it; 'roofline' is steps/s over the roofline of "
          f"the row's method and precision")
    print(f"{'run':24s} {'steps/s':>9s} {'SB3 near':>9s} {'x SB3':>7s} {'updates/s/seed':>15s} {'roofline':>9s} "
          f"{'peak MiB':>9s}")
    for row in rows:
        frac = row["steps_per_s"] / row["roofline_updates_per_s"]
        row |= {"ratio_to_sb3": row["steps_per_s"] / row["sb3_steps_per_s"], "roofline_fraction": frac}
        print(f"{row['run']:24s} {row['steps_per_s']:9.0f} {row['sb3_steps_per_s']:9.0f} {row['ratio_to_sb3']:7.2f} "
              f"{row['updates_per_s_per_seed']:15.0f} {frac:9.2f} {row['peak_rss_mib']:9.0f}")
    if args.json:
        from pathlib import Path

        from qdp.files import write_json

        write_json(Path(args.json), {"task": args.task, "threads": threads, "matmul_gflops": rates,
                                     "flops_per_update": flops("td3"),
                                     "roofline_updates_per_s": f32, "roofline_mixed_updates_per_s": mixed,
                                     "rows": rows, "sb3_runs": sb3_medians, "warm": warm, "measure": measure,
                                     "cpu": cpu_description(), "date": time.strftime("%Y-%m-%d %H:%M")})
    return 0

