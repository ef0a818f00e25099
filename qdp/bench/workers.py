"""One measurement of `qdp bench` in a fresh process (its own peak memory and thread setting): this engine's steps/s
at E seeds, or Stable-Baselines3's TD3 with the engine's hyper-parameters. `python -m qdp.bench.workers SPEC`."""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time


def engine_worker(task: str, seeds: int, warm: int, measure: int, repeats: int, threads: int, device: str,
                   method: str, dtype: str, compile: bool) -> dict:
    import torch

    from qdp.config import make_config
    from qdp.engine.train import Trainer
    from qdp.tasks import get_card

    card = get_card(task)
    # `threads` goes into the config: the Trainer sets torch's thread count from it (a bare set_num_threads here
    # would be undone by the Trainer's own, config.threads = 1 by default)
    sets = {"task": task, "method": method, "seeds": tuple(range(seeds)), "total_steps": warm + repeats * measure,
            "eval_every": 0, "device": device, "td3.learning_starts_episodes": 0.0, "threads": threads,
            "td3.hidden_dtype": dtype, "td3.compile": compile}
    config = make_config(sets)
    import tempfile

    with tempfile.TemporaryDirectory() as out:
        trainer = Trainer(config, card, out, checkpoint_every=10**12)
        trainer.prepare()
        trainer.learning_starts = 1  # an update costs the same whatever the buffer holds
        for _ in range(warm):  # includes torch.compile's compilation when td3.compile is on
            trainer.step_once()
        rates = []
        for _ in range(repeats):
            if device.startswith("cuda"):
                torch.cuda.synchronize()
            t = time.perf_counter()
            for _ in range(measure):
                trainer.step_once()
            if device.startswith("cuda"):
                torch.cuda.synchronize()
            rates.append(measure / (time.perf_counter() - t))
        steps, updates, effective = trainer.step, trainer.learner.updates, trainer.learner.effective()
        trainer.close()
    return {"steps_per_s": [seeds * r for r in rates], "updates_per_s_per_seed": rates, "steps": steps,
            "updates": updates, "threads": torch.get_num_threads(), "dtype": effective["td3.hidden_dtype"],
            "compile": effective["td3.compile"]}


def sb3_td3(task: str, buffer_size: int, learning_starts: int):
    """Stable-Baselines3's TD3 on `task` with this engine's hyper-parameters (paper Table I)."""
    import numpy as np
    from stable_baselines3 import TD3
    from stable_baselines3.common.noise import NormalActionNoise

    from qdp.config import TD3Config
    from qdp.tasks import get_card, make_env

    env, td3 = make_env(get_card(task)), TD3Config()  # the engine's defaults, read from the one place they live
    act_dim = env.action_space.shape[0]
    assert td3.actor_lr == td3.critic_lr, "SB3's TD3 takes one learning rate"
    return TD3("MlpPolicy", env, learning_rate=td3.actor_lr, buffer_size=buffer_size, learning_starts=learning_starts,
               batch_size=td3.batch_size, tau=td3.tau, gamma=td3.gamma, train_freq=1, gradient_steps=1,
               policy_delay=td3.policy_delay, target_policy_noise=td3.target_noise,
               target_noise_clip=td3.target_noise_clip,
               action_noise=NormalActionNoise(np.zeros(act_dim), td3.exploration_sigma * np.ones(act_dim)),
               policy_kwargs={"net_arch": [td3.hidden, td3.hidden]}, device="cpu", seed=0, verbose=0)


def sb3_worker(task: str, warm: int, measure: int, repeats: int, threads: int) -> dict:
    import torch

    torch.set_num_threads(threads)
    model = sb3_td3(task, buffer_size=warm + repeats * measure + 10, learning_starts=100)
    model.learn(total_timesteps=warm)
    rates = []
    for _ in range(repeats):
        t = time.perf_counter()
        model.learn(total_timesteps=measure, reset_num_timesteps=False)
        rates.append(measure / (time.perf_counter() - t))
    # the matmul rates of this moment and thread count: the roofline of the engine rows around this run
    from qdp.bench.roofline import matmul_gflops
    from qdp.engine.update import native_bf16

    # without native bfloat16 the engine's bf16 rows run float32 (and an emulated bf16 product takes seconds)
    gflops = {"float32": matmul_gflops(threads),
              "bfloat16": matmul_gflops(threads, dtype="bfloat16") if native_bf16("cpu") else None}
    return {"steps_per_s": rates, "updates_per_s_per_seed": rates, "threads": torch.get_num_threads(),
            "matmul_gflops": gflops}


def run_worker(spec: dict) -> dict:
    """Run one measurement in a subprocess; returns its result with the peak RSS in MiB."""
    env = dict(os.environ, OMP_NUM_THREADS=str(spec["threads"]))
    out = subprocess.run([sys.executable, "-m", "qdp.bench.workers", json.dumps(spec)], capture_output=True, text=True,
                         env=env, timeout=1800)
    if out.returncode != 0:
        raise RuntimeError(f"bench worker {spec} failed:\n{out.stderr[-2000:]}")
    result = json.loads(out.stdout.strip().splitlines()[-1])
    check_threads(spec, result)
    return result


def check_threads(spec: dict, result: dict) -> None:
    """Refuse a measurement whose effective thread count (torch's, read after the timed windows) is not the one
    the bench reports for it."""
    if result.get("threads") != spec["threads"]:
        raise RuntimeError(f"bench worker {spec['kind']} ran on {result.get('threads')} threads, not the "
                           f"{spec['threads']} the bench reports; its numbers would be mislabelled")


if __name__ == "__main__":
    spec = json.loads(sys.argv[1])
    if spec["kind"] == "sb3":
        result = sb3_worker(spec["task"], spec["warm"], spec["measure"], spec["repeats"], spec["threads"])
    else:
        result = engine_worker(spec["task"], spec["seeds"], spec["warm"], spec["measure"], spec["repeats"],
                                spec["threads"], spec["device"], spec["method"], spec["dtype"], spec["compile"])
    result["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps(result))
