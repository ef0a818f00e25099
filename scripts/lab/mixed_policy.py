"""What PHRL's walker does when a random share of its steps is the expert's: a run's final actor and the task's expert
each alone, then the actor with each step handed to the expert with probability --p (PHRL's asking, without
learning), with and without the actor's exploration noise --sigma (a run's last `sigma` in episodes.csv). Mean raw
return and episode length over --episodes episodes from fixed reset seeds. For asking whether mixing two walkers
that each walk makes one that falls (docs/lab/journal.md, "Phase three": PHRL's advice keeps its own gate open).
A run's final.pt stays in the run's folder (the study commits its logs, not its weights).

Usage: python scripts/lab/mixed_policy.py RUN/seed0/final.pt [--task walker2d] [--p 0.2] [--sigma 0.147]
"""

import argparse
from pathlib import Path

import numpy as np
import torch

from qdp import runfiles
from qdp.engine.advice.backends import default_expert_path
from qdp.engine.policy_io import load_policy
from qdp.tasks import env_dims, get_card, make_env

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("actor", type=Path, help=f"a run's {runfiles.POLICY}")
parser.add_argument("--task", default="walker2d")
parser.add_argument("--expert", type=Path, help="default: experts/<task>/expert.pt")
parser.add_argument("--p", type=float, default=0.2, help="probability that a step is the expert's")
parser.add_argument("--sigma", type=float, default=0.0, help="the actor's Gaussian exploration noise")
parser.add_argument("--episodes", type=int, default=6)
parser.add_argument("--seed", type=int, default=1000, help="first reset seed")
args = parser.parse_args()

torch.set_num_threads(1)
card = get_card(args.task)
dims = env_dims(card)
actor = load_policy(args.actor, card.id, *dims)
expert = load_policy(args.expert or default_expert_path(card.id, "expert"), card.id, *dims)


def run(p_expert: float, sigma: float) -> str:
    rng, env, results = np.random.default_rng(0), make_env(card), []
    for k in range(args.episodes):
        obs, _ = env.reset(seed=args.seed + k)
        total, steps, done = 0.0, 0, False
        while not done:
            x = torch.as_tensor(obs, dtype=torch.float32).view(1, 1, -1)
            if rng.random() < p_expert:
                action = expert(x)[0, 0].numpy()
            else:
                action = actor(x)[0, 0].numpy()
                if sigma:
                    action = np.clip(action + rng.normal(0.0, sigma, action.shape), -1.0, 1.0)
            obs, reward, terminated, truncated, info = env.step(action)
            total += info["reward_raw"]
            steps += 1
            done = terminated or truncated
        results.append((total, steps))
    env.close()
    values = np.array(results)
    return f"return {values[:, 0].mean():.0f} (min {values[:, 0].min():.0f}), length {values[:, 1].mean():.0f}"


print(f"{card.id}, {args.episodes} episodes from reset seed {args.seed}")
print(f"actor alone:                  {run(0.0, 0.0)}")
print(f"expert alone:                 {run(1.0, 0.0)}")
print(f"{args.p:.0%} of steps the expert's:    {run(args.p, 0.0)}")
if args.sigma:
    print(f"the same, actor's noise {args.sigma:g}: {run(args.p, args.sigma)}")
    print(f"actor alone, noise {args.sigma:g}:    {run(0.0, args.sigma)}")
