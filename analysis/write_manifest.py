"""Snakemake script: reports/all lists every figure and table with the profile that made them."""

from pathlib import Path

sm = snakemake  # noqa: F821
lines = [f"profile: {sm.params.profile}"] + [f"{p}\t{Path(p).stat().st_size}" for p in sm.input]
tmp = Path(sm.output[0]).with_suffix(".tmp")
tmp.write_text("\n".join(lines) + "\n")
tmp.replace(sm.output[0])
