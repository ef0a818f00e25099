"""A referee's other reading of an "about N episodes" claim. Convergence: per committed seed, the first episode whose
10-episode moving average of the raw training return has come a fraction of the way from the seed's start (the mean
raw return of its first 10 episodes) to its own final level (the mean raw return of its last 10% of training
episodes, the report's training-tail reading), instead of passing the task's success threshold (a way that also
reads negative returns). Advice stopping: the episode by which the seed has had that fraction of its advice, instead
of its last advised episode (where a cumulative advice curve flattens). Then the 90% t interval of the mean over
seeds against the claim's margin (paper value +- tolerance), as the report judges a `value` claim. A seed that never
reaches the fraction is left out and counted. For asking whether a verdict hangs on its reading
(docs/lab/journal.md, "Phase three").

Usage: python scripts/lab/plateau_reading.py --claim walker_conv_qdp [--fractions 0.8 0.9] [--study replication]
       python scripts/lab/plateau_reading.py --claim walker_advice_qdp --fractions 0.5 0.9 0.95
"""

import argparse

import numpy as np

from qdp import runfiles
from qdp.files import ROOT
from qdp.study.claims import load_claims, training_tail
from qdp.study.runs import read_episodes
from qdp.study.stats import first_crossing
from qdp.study.verdicts import equivalence, t_interval

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--claim", required=True, help="a `kind: value` claim on convergence or last_advice, by its id "
                                                     "in analysis/reference/paper_claims.yaml")
parser.add_argument("--fractions", type=float, nargs="+", default=[0.8, 0.9])
parser.add_argument("--study", default="replication")
parser.add_argument("--window", type=int, default=10)
args = parser.parse_args()

claims = {c["id"]: c for c in load_claims(ROOT / "analysis" / "reference" / "paper_claims.yaml")}
if args.claim not in claims:
    raise SystemExit(f"no claim {args.claim!r} in analysis/reference/paper_claims.yaml")
claim = claims[args.claim]
if claim["kind"] != "value" or claim["metric"] not in ("convergence", "last_advice"):
    raise SystemExit(f"{args.claim} is a {claim['kind']} claim on {claim['metric']}, not an 'about N episodes' one")
low, high = claim["paper_value"] * (1 - claim["tolerance"]), claim["paper_value"] * (1 + claim["tolerance"])
logs = sorted((ROOT / "results" / args.study / claim["task"] / claim["method"]).glob(f"seed*/{runfiles.EPISODES}"))
if not logs:
    raise SystemExit(f"no cells under results/{args.study}/{claim['task']}/{claim['method']}/")
of = "way from its start to its final level" if claim["metric"] == "convergence" else "advice"
print(f"{claim['text']}: margin {low:.0f}-{high:.0f} episodes; {len(logs)} seeds")
for fraction in args.fractions:
    reached, never = [], 0
    for log in logs:
        run = read_episodes(log, claim["method"], 0).sort_values("episode")
        if claim["metric"] == "convergence":
            start, final = run["return_raw"].head(args.window).mean(), training_tail(run)["return_raw"].mean()
            # the report's first crossing (a full window above the level), of this seed's own level
            episode = first_crossing(run["return_raw"].to_numpy(), start + fraction * (final - start), args.window)
        else:
            advice = run["advice"].cumsum().to_numpy()
            above = np.flatnonzero((advice >= fraction * advice[-1]) & (advice > 0))
            episode = float(run["episode"].iloc[above[0]]) if above.size else float("nan")
        if np.isnan(episode):
            never += 1
        else:
            reached.append(int(episode))
    values = np.array(reached, dtype=float)
    if values.size < 2:
        print(f"{fraction:.0%} of the seed's {of}: {reached}, {never} never")
        continue
    mean, lo, hi = t_interval(values)
    side = {"inside": "inside", "outside": "wholly outside", "open": "overlapping"}[equivalence(lo, hi, low, high)]
    print(f"{fraction:.0%} of the seed's {of}: episodes {', '.join(map(str, reached))}"
          f"{f' ({never} never)' if never else ''}; mean {mean:.0f}, 90% [{lo:.0f}, {hi:.0f}]: {side} "
          f"the margin")
