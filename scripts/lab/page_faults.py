"""Minor page faults and ms per update of `TD3Learner.update` on fixed tensors (Walker2d sizes, batch 256), with glibc's
thresholds raised (qdp.engine.allocator, the default) or left as they are (--off).

Usage: python scripts/lab/page_faults.py [--seeds E] [--dtype float32|bfloat16] [--eager] [--threads T] [--off]
                                     [--warm 30] [--updates 100]
Prints one line: faults per update, ms per update (after `--warm` updates, over `--updates`).
"""

import argparse
import resource
import time

import torch

from qdp.config import make_config
from qdp.engine import allocator
from qdp.engine.update import TD3Learner


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--dtype", default="bfloat16")
    ap.add_argument("--eager", action="store_true", help="the eager update instead of td3.compile")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--off", action="store_true", help="leave glibc's mmap and trim thresholds as they are")
    ap.add_argument("--warm", type=int, default=30)
    ap.add_argument("--updates", type=int, default=100)
    args = ap.parse_args()
    if args.off:
        allocator._done = False  # as if raising them had failed: TD3Learner leaves them alone
    torch.set_num_threads(args.threads)
    E, B = args.seeds, 256
    learner = TD3Learner(make_config({"method": "td3", "seeds": tuple(range(E)), "td3.hidden_dtype": args.dtype,
                                      "td3.compile": not args.eager}), 17, 6, torch.device("cpu"))
    batch = (torch.randn(E, B, 17), torch.rand(E, B, 6) * 2 - 1, torch.randn(E, B), torch.randn(E, B, 17),
             torch.zeros(E, B))
    noise = torch.randn(E, B, 6) * 0.2
    for _ in range(args.warm):
        learner.update(batch, noise)
    before, t = resource.getrusage(resource.RUSAGE_SELF).ru_minflt, time.perf_counter()
    for _ in range(args.updates):
        learner.update(batch, noise)
    ms = (time.perf_counter() - t) / args.updates * 1e3
    faults = (resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before) / args.updates
    path, thresholds = "eager" if args.eager else "compiled", "default" if args.off else "raised"
    print(f"E={E} {args.dtype} {path} thresholds {thresholds}: {faults} faults per update, {ms:.2f} ms per update")


if __name__ == "__main__":
    main()
