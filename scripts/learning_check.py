"""The learning check's table (docs/performance.md): Pendulum, td3 and qdp-hrl, seeds 0-2, one run folder each.

Usage: python scripts/learning_check.py ROOT     (ROOT holds td3/ and qdp-hrl/ from `qdp train --out ROOT/<method>`)
Prints per method: final deterministic eval per seed and mean, the seed-mean eval curve at 5k..25k steps,
the first episode with R_episode > -400 per seed, advice per seed, and the last advised episode per seed.
"""

import sys

import pandas as pd

root = sys.argv[1]
for method in ("td3", "qdp-hrl"):
    finals, curves, cross, advice, last = [], [], [], [], []
    for seed in (0, 1, 2):
        evals = pd.read_csv(f"{root}/{method}/seed{seed}/evals.csv")
        episodes = pd.read_csv(f"{root}/{method}/seed{seed}/episodes.csv")
        finals.append(evals.return_mean.iloc[-1])
        curves.append(evals.set_index("step").return_mean)
        above = episodes[episodes.r_episode > -400]
        cross.append(int(above.episode.iloc[0]) if len(above) else None)
        advice.append(int(episodes.advice.sum()))
        advised = episodes[episodes.advice > 0]
        last.append(int(advised.episode.iloc[-1]) if len(advised) else None)
    curve = pd.concat(curves, axis=1).mean(axis=1)
    print(f"{method}: final {', '.join(f'{x:.1f}' for x in finals)} (mean {sum(finals) / 3:.1f}); "
          f"curve {' / '.join(f'{curve[k]:.0f}' for k in (5000, 10000, 15000, 20000, 25000))}; "
          f"R_episode > -400 at episode {cross}; advice {advice}; last advised episode {last}; "
          f"wall {evals.wall_time.iloc[-1]:.0f} s")
