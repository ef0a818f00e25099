"""The verdicts of one task's claims from the cells shipped so far (a study still running): the report's own rules
(qdp.study.claims.judge_all, the study's config) on results/<study>/<task>/<method>/seed*/, methods not yet in
listed as "not run". A look at a study in progress, not the report; docs/replication.md quotes its output. Its
q_value is over the claims it judges (one task, or --ids), the report's over every claim of the study.

Usage: python scripts/lab/interim_claims.py [--study replication] [--task lunarlander] [--ids ID ...] [--csv PATH]
       [--frontier]
(--csv: every column of the judged rows, as the report's claims.csv has them; --frontier: also the report's frontier
in numbers, qdp.study.tables.frontier_frame, of the cells shipped so far)
"""

import argparse
import json
import sys

import pandas as pd
import yaml

from qdp import runfiles as files
from qdp.files import ROOT
from qdp.study.claims import judge_all, load_claims, per_seed_metrics
from qdp.study.design import StudyConfig
from qdp.study.tables import FRONTIER_HEADERS, frontier_frame
from qdp.tasks import get_card


def committed_metrics(study_name: str, task: str) -> tuple[StudyConfig, pd.DataFrame]:
    """The study's config and the report's per-seed metrics (qdp.study.claims.per_seed_metrics) of the task's cells
    shipped so far under results/<study>/<task>/."""
    study = StudyConfig.from_dict(yaml.safe_load((ROOT / "config" / f"{study_name}.yaml").read_text()))
    card, root = get_card(task), ROOT / "results" / study_name / task
    frames = {"episodes": [], "evals": []}
    for method in study.methods:
        for seed in study.seeds_of(task):
            folder = root / method / f"seed{seed}"
            if (folder / files.EPISODES).is_file():
                for kind in frames:
                    frames[kind].append(pd.read_csv(folder / f"{kind}.csv").assign(method=method, seed=seed))
    if not frames["episodes"]:
        sys.exit(f"no shipped cell under {root}")
    episodes, evals = (pd.concat(frames[k], ignore_index=True) for k in ("episodes", "evals"))
    baseline = ROOT / "results" / study_name / "baselines" / f"{task}_random.json"
    if not baseline.is_file():
        sys.exit(f"{baseline} is missing: snakemake -j1 --configfile config/{study_name}.yaml -- "
                 f"{baseline.relative_to(ROOT)}")
    random = json.loads(baseline.read_text())
    expert = json.loads((ROOT / "experts" / task / "expert.json").read_text())
    return study, per_seed_metrics(episodes, evals, task, card.success_threshold, card.return_gate, random["mean"],
                                   expert["expert"]["eval_mean"], study.smoothing_window)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", default="replication")
    parser.add_argument("--task", default="lunarlander")
    parser.add_argument("--ids", nargs="*", help="only these claim ids (default: every claim of the task)")
    parser.add_argument("--csv", help="also write every column of the judged rows to this file")
    parser.add_argument("--frontier", action="store_true", help="also print the frontier in numbers")
    args = parser.parse_args()
    study, metrics = committed_metrics(args.study, args.task)
    card = get_card(args.task)
    claims = [c for c in load_claims(ROOT / study.claims) if c["task"] == args.task
              and (not args.ids or c["id"] in args.ids)]
    table = judge_all(claims, metrics, [args.task], study.bootstrap_reps, study.bootstrap_seed,
                      {args.task: card.paper_episodes})
    shown = ["episodes", "convergence", "convergence_first", "convergence_first_steps", "last_advice", "advice_total"]
    print(metrics.groupby("method")[shown].agg(lambda c: " ".join(f"{v:g}" for v in c)).to_string())
    print()
    columns = [c for c in ("id", "verdict", "seeds", "censored", "estimate", "ci_low", "ci_high", "p_value", "q_value",
                           "other_readings", "robust", "one_seed_out", "decided_by") if c in table]
    with pd.option_context("display.max_colwidth", 60, "display.width", 250):
        print(table[columns].to_string(index=False))
    if args.csv:
        table.to_csv(args.csv, index=False)
    if args.frontier:
        print()
        print(frontier_frame(metrics, args.task).rename(columns=FRONTIER_HEADERS).to_string(index=False))


if __name__ == "__main__":
    main()
