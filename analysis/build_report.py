"""Snakemake script: reports/<name>/index.html (logic in qdp.study.report)."""

import json
import sys
from pathlib import Path

import pandas as pd

from qdp.provenance import git_changes, git_revision, package_versions
from qdp.study.claims_table import follow_up_rows
from qdp.study.report import build

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sm = snakemake  # noqa: F821
tables = {Path(p).stem: pd.read_csv(p) for p in sm.input.tables}
figures = {Path(p).stem: Path(p) for p in sm.input.figures}
captions = {p.stem: " ".join(p.read_text().split()) for p in Path(sm.params.captions).glob("*.rst")}
experts = {t: json.load(open(p)) for t, p in zip(sm.params.tasks, sm.input.experts)}
randoms = {t: json.load(open(p)) for t, p in zip(sm.params.tasks, sm.input.randoms)}
# reports (this one's own outputs are rewritten by the very run that builds it, another study's are no input of it)
# and the DAG's logs: not a modified input
changes = git_changes(ignore=("reports", "logs"), untracked=True) or []  # an uncommitted cell is an input too
meta = {"config": dict(sm.params.config), "versions": package_versions(),
        "git": git_revision(ignore=("reports", "logs"), changes=changes), "git_changes": changes}
# provenance from each cell's own config.json (written beside its logs; not a DAG input: a cell's logs are)
cells = {t: {m: [json.load(open(p)) if Path(p).is_file() else {} for p in paths] for m, paths in methods.items()}
         for t, methods in dict(sm.params.cells).items()}
# the later studies that re-tested a claim of this one (config follow_ups): their own claims tables
later = follow_up_rows(dict(sm.params.follow_ups), tables.get("claims"),
                       {Path(p).parts[-3]: pd.read_csv(p) for p in sm.input.follow_ups})
build(Path(sm.output[0]), sm.params.profile, list(sm.params.tasks), figures, captions, tables, experts, meta, randoms,
      cells, later)
