"""Snakemake script: the PHRL setting of a budget-matched variant from the finished runs it matches."""

import json
import sys

from qdp.engine.runlog import EPISODE_COLUMNS
from qdp.study.matching import match_advice, set_args
from qdp.study.runs import read_episodes

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sm = snakemake  # noqa: F821
runs = [read_episodes(path, sm.params.matched, seed, EPISODE_COLUMNS)
        for path, seed in zip(sm.input.logs, sm.params.seeds)]
record = match_advice(runs, sm.params.return_gate)
record |= {"task": sm.wildcards.task, "variant": sm.wildcards.method, "matches": sm.params.matched,
           "seeds": list(sm.params.seeds), "logs": list(sm.input.logs)}
with open(sm.output.record, "w") as f:
    json.dump(record, f, indent=2)
with open(sm.output.sets, "w") as f:
    f.write(set_args(record) + "\n")
print(f"{sm.wildcards.task}/{sm.wildcards.method}: {set_args(record)} (mean advice {record['mean_total']:.0f} of "
      f"{sm.params.matched} over {len(runs)} seeds)", file=sys.stderr)
