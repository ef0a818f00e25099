"""How much of a per-seed metric's spread the seed itself sets: every method of a study runs seed s on the same reset
seeds (training and evaluation) from the same initial weights, so two methods' values on one seed are paired. Per
pair of methods (each claim's method/versus, and each method against td3), over the seeds both have: the Spearman
correlation of their per-seed values, the mean difference with the unpaired 95% Welch interval
(qdp.study.verdicts.welch_interval, what the verdict rules use for an unpaired claim) and the 95% t interval of the
per-seed differences with the one-sided sign-flip p-values of "method above versus" and "below" (what they use for
a `paired: true` claim). A correlation near 1 and a paired interval much narrower than the unpaired one say the
seeds' shared episodes, not the methods, make most of the spread.

Usage: python scripts/lab/seed_pairing.py [--study zoo] [--task pendulum] [--column final_score_train] [--per-seed]
       [--pair METHOD VERSUS ...]
(--column: a column of the report's per_seed.csv; default the primary reading of final_score; --per-seed: also
each pair's difference seed by seed; --pair, repeatable: only these pairs, e.g. two rules' points of a frontier at
about the same advice)
       python scripts/lab/seed_pairing.py --power MEAN SD SEEDS [--round]
(the paired rule's power: the share of 2000 simulated studies of SEEDS normal per-seed differences, rounded to
integers with --round as episode counts are, that it calls "reproduced")
"""

import argparse

import numpy as np
import pandas as pd
from interim_claims import committed_metrics

from qdp.files import ROOT
from qdp.study.claims import READINGS, judge_reading, load_claims
from qdp.study.verdicts import sign_flip_p, t_interval, welch_interval


def pairs(study, task: str, methods: set[str]) -> list[tuple[str, str]]:
    """(method, versus) of the task's two-method claims, then each method against td3; both must have cells."""
    listed = [(c["method"], c["versus"]) for c in load_claims(ROOT / study.claims) if c["task"] == task
              and c.get("versus")]
    listed += [(m, "td3") for m in study.methods if m != "td3"]
    seen, out = set(), []
    for a, b in listed:
        if a in methods and b in methods and frozenset((a, b)) not in seen:
            seen.add(frozenset((a, b)))
            out.append((a, b))
    return out


def pairing_table(metrics: pd.DataFrame, pairs_: list[tuple[str, str]], column: str) -> pd.DataFrame:
    """One row per pair: seeds in common, Spearman rho, mean difference, the unpaired and the paired 95% interval."""
    wide = metrics.pivot_table(index="seed", columns="method", values=column)
    rows = []
    for a, b in pairs_:
        both = wide[[a, b]].dropna()
        if len(both) < 3:
            continue
        diff, low, high = welch_interval(both[a], both[b], level=0.95)
        _, plow, phigh = t_interval(both[a] - both[b], level=0.95)
        ratio = (high - low) / (phigh - plow) if phigh > plow else float("inf")
        rows.append({"method": a, "versus": b, "seeds": len(both), "rho": both[a].corr(both[b], method="spearman"),
                     "difference": diff, "unpaired_low": low, "unpaired_high": high, "paired_low": plow,
                     "paired_high": phigh, "p_above": sign_flip_p(both[a] - both[b]),
                     "p_below": sign_flip_p(both[b] - both[a]), "width_ratio": ratio,
                     "seed_spread": both.mean(axis=1).std(ddof=1)})
    return pd.DataFrame(rows)


def per_seed_differences(metrics: pd.DataFrame, pairs_: list[tuple[str, str]], column: str) -> pd.DataFrame:
    """method - versus per seed (rows) and pair (columns), on the seeds both have."""
    wide = metrics.pivot_table(index="seed", columns="method", values=column)
    return pd.DataFrame({f"{a} - {b}": wide[a] - wide[b] for a, b in pairs_})


def paired_power(mean: float, sd: float, seeds: int, rounded: bool, studies: int = 2000) -> float:
    """Share of simulated studies of per-seed differences in which the report's rule for a `paired` "more" claim
    (qdp.study.claims.judge_reading) says "reproduced"."""
    claim = {"kind": "more", "metric": "advice_total", "method": "a", "versus": "b", "paired": True}
    rng = np.random.default_rng(0)
    hits = 0
    for _ in range(studies):
        d = rng.normal(mean, sd, seeds)
        part = pd.DataFrame({"method": ["a"] * seeds + ["b"] * seeds, "seed": [*range(seeds)] * 2,
                             "advice_total": np.concatenate([np.round(d) if rounded else d, np.zeros(seeds)])})
        hits += judge_reading(claim, part, "advice_total", "mean")["verdict"] == "reproduced"
    return hits / studies


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", default="replication")
    parser.add_argument("--task", default="pendulum")
    parser.add_argument("--column", default=READINGS["final_score"][0][1])
    parser.add_argument("--power", nargs=3, type=float, metavar=("MEAN", "SD", "SEEDS"))
    parser.add_argument("--round", action="store_true", help="with --power: differences rounded to integers")
    parser.add_argument("--per-seed", action="store_true", help="also each pair's difference seed by seed")
    parser.add_argument("--pair", nargs=2, action="append", metavar=("METHOD", "VERSUS"),
                        help="only this pair (repeatable); default: each claim's pair and each method against td3")
    args = parser.parse_args()
    if args.power:
        mean, sd, seeds = args.power
        print(f"power {paired_power(mean, sd, int(seeds), args.round):.3f} (2000 studies, seed 0)")
        return
    study, metrics = committed_metrics(args.study, args.task)
    if args.column not in metrics:
        raise SystemExit(f"--column {args.column!r} is not a per-seed metric; one of: {', '.join(metrics.columns)}")
    have = set(metrics["method"])
    if args.pair:
        unknown = sorted({m for pair in args.pair for m in pair} - have)
        if unknown:
            raise SystemExit(f"--pair names {unknown}, which have no committed cells under results/{args.study}/"
                             f"{args.task}; those with cells: {', '.join(sorted(have))}")
        listed = [tuple(pair) for pair in args.pair]
    else:
        listed = pairs(study, args.task, have)
    table = pairing_table(metrics, listed, args.column)
    if table.empty:
        raise SystemExit(f"no pair of methods with 3 or more seeds in common under results/{args.study}/{args.task}")
    print(f"{args.study} / {args.task} / {args.column}: seed_spread is the std over seeds of the pair's per-seed mean")
    kept = set(zip(table["method"], table["versus"]))
    left = [f"{a} vs {b}" for a, b in listed if (a, b) not in kept]
    if left:
        print(f"left out, fewer than 3 seeds in common: {', '.join(left)}")
    with pd.option_context("display.width", 250, "display.float_format", "{:.4g}".format):
        print(table.to_string(index=False))
        if args.per_seed:
            print(per_seed_differences(metrics, listed, args.column).to_string())


if __name__ == "__main__":
    main()
