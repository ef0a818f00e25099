"""Snakemake script: reports/all lists every figure and table with the profile that made them."""

from pathlib import Path

from qdp.files import write_text

sm = snakemake  # noqa: F821
lines = [f"profile: {sm.params.profile}"] + [f"{p}\t{Path(p).stat().st_size}" for p in sm.input]
write_text(Path(sm.output[0]), "\n".join(lines) + "\n")
