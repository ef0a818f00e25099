"""The zoo's two tables of one task, from its committed cells, as the data files docs/zoo.md cites:
`docs/data/<study>_<task>_cells.csv` (one row per method: seeds, advised steps per seed, median context switches,
the last-`window`-episode training return; scripts/lab/interim_cells.py's numbers) and
`docs/data/<study>_<task>_frontier.csv` (every method but TD3: its query-rule family, advice, switches and its final
score minus TD3's, paired over the seeds both have, with the 95% t interval; scripts/lab/seed_pairing.py's rows
`<method>` vs `td3`). tests/test_zoo_tables.py recomputes both files from the logs.

Usage: python scripts/lab/zoo_tables.py [--study zoo] [--task lunarlander] [--window 10] [--write]
(without --write: print both tables; with it: write the two CSVs)
"""

import argparse

import pandas as pd
from interim_cells import committed_logs, per_seed
from seed_pairing import committed_metrics, pairing_table

from qdp.files import ROOT
from qdp.study.claims import READINGS
from qdp.study.layout import query_family

DATA = ROOT / "docs" / "data"
"""Where the tables' CSVs live."""


def paths(study_name: str, task: str) -> tuple:
    """The (cells, frontier) CSVs of a task."""
    return DATA / f"{study_name}_{task}_cells.csv", DATA / f"{study_name}_{task}_frontier.csv"


def cells_table(cells: pd.DataFrame, order: list[str], budgets: dict[str, int | None]) -> pd.DataFrame:
    """One row per committed method, in the study's order: seeds (space-separated), the advice cap (0: none), advice
    per seed (min, max), median switches, the final training return (median, min, max; rounded)."""
    rows = []
    for method in [m for m in order if m in set(cells["method"])]:
        run = cells[cells["method"] == method]
        final = run["final_return"]
        rows.append({"method": method, "seeds": " ".join(map(str, sorted(run["seed"]))),
                     "advice_cap": budgets.get(method) or 0,
                     "advice_min": int(run["advice"].min()), "advice_max": int(run["advice"].max()),
                     "switches_median": float(run["switches"].median()),
                     "return_median": round(final.median()), "return_min": round(final.min()),
                     "return_max": round(final.max())})
    return pd.DataFrame(rows)


def frontier_table(cells: pd.DataFrame, gaps: pd.DataFrame, order: list[str], rules: dict[str, str]) -> pd.DataFrame:
    """Every method but TD3, grouped by rule family (QDP first, then random asking, then the others in the study's
    order), each group in order of mean advice: advice (min, max), median switches and the final score minus TD3's
    with its paired 95% interval (empty where fewer than 3 seeds pair with TD3's), rounded to 3 decimals."""
    methods = [m for m in order if m in set(cells["method"]) and m != "td3"]
    families = list(dict.fromkeys(["qdp", "random", *(rules[m] for m in methods)]))
    advice = cells.groupby("method")["advice"].mean()
    gaps = gaps.set_index("method") if len(gaps) else pd.DataFrame()
    rows = []
    for family in families:
        for method in sorted((m for m in methods if rules[m] == family), key=lambda m: advice[m]):
            run = cells[cells["method"] == method]
            row = {"rule": family, "method": method, "advice_min": int(run["advice"].min()),
                   "advice_max": int(run["advice"].max()), "switches_median": float(run["switches"].median()),
                   "score_minus_td3": None, "paired_low": None, "paired_high": None}
            if method in gaps.index:
                gap = gaps.loc[method]
                row |= {"score_minus_td3": round(gap["difference"], 3), "paired_low": round(gap["paired_low"], 3),
                        "paired_high": round(gap["paired_high"], 3)}
            rows.append(row)
    return pd.DataFrame(rows)


def tables(study_name: str, task: str, window: int = 10) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The task's cells table and frontier table from its committed cells."""
    logs = committed_logs(study_name, task)
    if not logs:
        raise SystemExit(f"no committed cells under results/{study_name}/{task}/")
    cells = per_seed(logs, window)
    study, metrics = committed_metrics(study_name, task)
    configs = {m: study.run_config(m, task) for m in study.methods}
    rules = {m: query_family(c.advice.query_rule, c.advice.advisor) for m, c in configs.items()}
    budgets = {m: c.advice.advice_cap for m, c in configs.items()}
    have = set(metrics["method"])
    gaps = pairing_table(metrics, [(m, "td3") for m in study.methods if m != "td3" and m in have and "td3" in have],
                         READINGS["final_score"][0][1])
    return cells_table(cells, study.methods, budgets), frontier_table(cells, gaps, study.methods, rules)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", default="zoo")
    parser.add_argument("--task", default="pendulum")
    parser.add_argument("--window", type=int, default=10)
    parser.add_argument("--write", action="store_true", help="write the two CSVs under docs/data/")
    args = parser.parse_args()
    frames = tables(args.study, args.task, args.window)
    if not args.write:
        print("\n\n".join(frame.to_string(index=False) for frame in frames))
        return
    DATA.mkdir(exist_ok=True)
    for frame, path in zip(frames, paths(args.study, args.task)):
        frame.to_csv(path, index=False)
        print(f"{path.relative_to(ROOT)}: {len(frame)} rows")


if __name__ == "__main__":
    main()
