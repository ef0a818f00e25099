"""The learning checks' tables (docs/performance.md): td3 and qdp-hrl, seeds 0-2, one run folder per method.

Usage: python scripts/lab/learning_check.py ROOT [TASK]
  ROOT holds td3/ and qdp-hrl/ (from `qdp train --out ROOT/<method>`), or one such folder per path
  (ROOT/eager/, ROOT/fast/: what scripts/lab/learning_checks.sh writes per task), which are then compared.
  TASK (default: the task in the runs' config.json) sets the R_episode level counted: the card's I_R.
Prints per path and method: final deterministic eval per seed and mean, per seed the mean of all evals
(the area under the eval curve) and of the last 50 training episodes' raw return, the first episode with
R_episode > I_R, advice, the last advised episode and the run's wall time; for two paths, the per-seed
differences of the final eval.
"""

import json
import sys
from pathlib import Path

import pandas as pd

from qdp import runfiles as files
from qdp.tasks import get_card

METHODS = ("td3", "qdp-hrl")


def summarise(run: Path, level: float) -> dict:
    finals, auc, last50, cross, advice, last, seeds = [], [], [], [], [], [], []
    for seed_dir in sorted(run.glob("seed*"), key=lambda p: int(p.name[4:])):
        evals = pd.read_csv(seed_dir / files.EVALS)
        episodes = pd.read_csv(seed_dir / files.EPISODES)
        seeds.append(int(seed_dir.name[4:]))
        finals.append(float(evals.return_mean.iloc[-1]))
        auc.append(float(evals.return_mean.mean()))
        last50.append(float(episodes.return_raw.tail(50).mean()))
        above = episodes[episodes.r_episode > level]
        cross.append(int(above.episode.iloc[0]) if len(above) else None)
        advice.append(int(episodes.advice.sum()))
        advised = episodes[episodes.advice > 0]
        last.append(int(advised.episode.iloc[-1]) if len(advised) else None)
        wall = float(evals.wall_time.iloc[-1])
    return {"seeds": seeds, "final": finals, "auc": auc, "last50": last50, "cross": cross, "advice": advice,
            "last": last, "wall": wall}


def main(root: Path, task: str | None) -> None:
    paths = [p for p in ("eager", "fast") if (root / p).is_dir()] or [None]
    folders = {p: root / p if p else root for p in paths}
    if task is None:
        task = json.loads((folders[paths[0]] / METHODS[0] / files.RECORD).read_text())["config"]["task"]
    level = get_card(task).return_gate
    table = {}
    for path, folder in folders.items():
        for method in METHODS:
            s = table[path, method] = summarise(folder / method, level)
            mean = sum(s["final"]) / len(s["final"])
            print(f"{path or '-':5s} {method:8s} final {', '.join(f'{x:.1f}' for x in s['final'])} (mean {mean:.1f}); "
                  f"mean eval over the run {', '.join(f'{x:.1f}' for x in s['auc'])}; last 50 ep. (raw) "
                  f"{', '.join(f'{x:.1f}' for x in s['last50'])}; R_episode > {level:g} at episode "
                  f"{s['cross']}; advice {s['advice']}; last advised {s['last']}; wall {s['wall'] / 60:.0f} min")
    if len(paths) == 2:
        for method in METHODS:
            a, b = table["eager", method], table["fast", method]
            diffs = [y - x for x, y in zip(a["final"], b["final"])]
            spread = max(a["final"]) - min(a["final"])
            print(f"{method}: fast - eager final eval per seed {', '.join(f'{d:+.1f}' for d in diffs)}; "
                  f"eager seed spread (max - min) {spread:.1f}; wall eager/fast {a['wall'] / b['wall']:.2f}")


if __name__ == "__main__":
    main(Path(sys.argv[1]), sys.argv[2] if len(sys.argv) > 2 else None)
