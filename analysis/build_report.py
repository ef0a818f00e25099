"""Snakemake script: reports/<profile>/index.html (logic in qdp.report)."""

import json
import sys
from pathlib import Path

import pandas as pd

from qdp.report import build
from qdp.runlog import git_revision, package_versions

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sm = snakemake  # noqa: F821
titles = {"claims": "The paper's claims, measured", "aggregates": "Aggregates over tasks (expert-normalised)",
          "probability_of_improvement": "Probability of improvement of QDP-HRL",
          "human_cost": "Human cost", "summary": "Per task and method", "sample_efficiency": "Sample efficiency",
          "per_seed": "Per seed"}
tables = {titles[Path(p).stem]: pd.read_csv(p) for p in sm.input.tables}
ordered = {t: tables[t] for t in titles.values() if t in tables}
figures = [(p, Path(p).stem.replace("_", " ")) for p in sm.input.figures]
experts = {t: json.load(open(p)) for t, p in zip(sm.params.tasks, sm.input.experts)}
meta = {"config": dict(sm.params.config), "versions": package_versions(), "git": git_revision()}
build(Path(sm.output[0]), sm.params.profile, figures, ordered, experts, meta)
