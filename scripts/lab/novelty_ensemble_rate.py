"""Does the novelty rule ask at its target rate with the actor ensemble (advice.novelty_ensemble)? A short Pendulum
run of one seed with the tests' small networks (tests/conftest.py TINY, eager update) and an untrained stand-in
advisor, so the return gate stays open: the share of steps asked, per episode and over the run, for the twin
critics' score, the ensemble's with its window rescored every RESCORE_EVERY steps, and (--stale) the ensemble's with
no rescoring, whose falling scores pass far fewer than the target (docs/deviations.md 35).

Usage: python scripts/lab/novelty_ensemble_rate.py [--steps 6000] [--members 3] [--stale]   (~1.5 min a run here)
"""

import argparse
import sys
import tempfile
from pathlib import Path

import pandas as pd

from qdp import runfiles as files
from qdp.config import make_config
from qdp.engine.advice import ensemble
from qdp.engine.train import Trainer
from qdp.files import ROOT
from qdp.tasks import get_card

sys.path.insert(0, str(ROOT / "tests"))
from conftest import TINY, make_policy_file  # noqa: E402


def ask_rates(out: Path, expert: Path, steps: int, members: int) -> pd.Series:
    sets = {"task": "pendulum", "method": "qdp-hrl", "seeds": (0,), "total_steps": steps, **TINY,
            "advice.query_rule": "novelty", "advice.novelty_ensemble": members}
    trainer = Trainer(make_config(sets), get_card("pendulum"), out, expert=expert)
    trainer.run()
    trainer.close()
    episodes = pd.read_csv(files.seed_dir(out, 0) / files.EPISODES)
    return episodes["queries"] / episodes["length"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=6000)
    parser.add_argument("--members", type=int, default=3)
    parser.add_argument("--stale", action="store_true", help="also the ensemble without rescoring its window")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp())
    expert = make_policy_file(tmp / "advisor.pt", "pendulum")
    runs = [("twin critics", 0, ensemble.RESCORE_EVERY), (f"{args.members} actors", args.members,
                                                           ensemble.RESCORE_EVERY)]
    if args.stale:
        runs.append((f"{args.members} actors, never rescored", args.members, 10**12))
    target = make_config({"method": "qdp-hrl", "advice.query_rule": "novelty"}).advice.target_rate
    for i, (name, members, every) in enumerate(runs):
        ensemble.RESCORE_EVERY = every
        rates = ask_rates(tmp / f"run{i}", expert, args.steps, members)
        print(f"{name:<28} asked {rates.mean():.3f} of steps (target {target}); per episode: "
              f"{' '.join(f'{r:.2f}' for r in rates)}")


if __name__ == "__main__":
    main()
