"""What one env step of a method costs, and how much of it is the update: a Trainer's step loop (acting, the query rule,
the advisor, the env, the buffers, `TD3Learner.learn`) timed with `learn` timed apart, then the step's eager ops under
the torch profiler.

Usage: python scripts/lab/step_cost.py [--task walker2d] [--methods td3 phrl qdp-hrl] [--seeds 1] [--threads 1]
                                   [--dtype float32|bfloat16] [--eager] [--steps 300] [--table]
Prints, per method, ms per step and the ms of it in `learn` (sampling + update); what is left is the rest of the
step (env, acting, the rule's critic call, the expert, B_h). The update runs from the first step (as `qdp bench`).
"""

import argparse
import tempfile
import time

from torch.profiler import ProfilerActivity, profile

from qdp.config import make_config
from qdp.engine.train import Trainer
from qdp.tasks import get_card


def step_cost(task, method, seeds, threads, dtype, compiled, steps, table=False):
    config = make_config({"task": task, "method": method, "seeds": tuple(range(seeds)), "total_steps": 3 * steps + 10,
                          "eval_every": 0, "td3.learning_starts_episodes": 0.0, "threads": threads,
                          "td3.hidden_dtype": dtype, "td3.compile": compiled})
    with tempfile.TemporaryDirectory() as out:
        trainer = Trainer(config, get_card(task), out, checkpoint_every=10**12)
        trainer.prepare()
        trainer.learning_starts = 1
        for _ in range(steps):  # compiling, the first episodes
            trainer.step_once()
        learn, in_learn = trainer.learner.learn, [0.0]

        def timed(*args):
            t = time.perf_counter()
            learn(*args)
            in_learn[0] += time.perf_counter() - t

        trainer.learner.learn = timed
        t = time.perf_counter()
        for _ in range(steps):
            trainer.step_once()
        per_step = (time.perf_counter() - t) / steps * 1e3
        trainer.learner.learn = learn
        if table:
            with profile(activities=[ProfilerActivity.CPU]) as prof:
                for _ in range(min(steps, 100)):
                    trainer.step_once()
            print(prof.key_averages().table(sort_by="self_cpu_time_total", row_limit=25))
        trainer.close()
    return per_step, in_learn[0] / steps * 1e3


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="walker2d")
    ap.add_argument("--methods", nargs="+", default=["td3", "phrl", "qdp-hrl"])
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--dtype", default="float32")
    ap.add_argument("--eager", action="store_true", help="the eager update instead of td3.compile")
    ap.add_argument("--steps", type=int, default=300, help="steps of warm-up, then steps timed")
    ap.add_argument("--table", action="store_true", help="also the profiler's table of a step's ops")
    args = ap.parse_args()
    print(f"{args.task}, E={args.seeds}, {args.dtype}, {'eager' if args.eager else 'compiled'}, {args.threads} "
          f"thread(s), {args.steps} steps timed after {args.steps}; {time.strftime('%Y-%m-%d %H:%M')}")
    print(f"{'method':10s} {'ms/step':>8s} {'learn':>8s} {'rest':>8s}")
    for method in args.methods:
        step, learn = step_cost(args.task, method, args.seeds, args.threads, args.dtype, not args.eager, args.steps,
                                args.table)
        print(f"{method:10s} {step:8.2f} {learn:8.2f} {step - learn:8.2f}", flush=True)


if __name__ == "__main__":
    main()
