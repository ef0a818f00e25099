"""The study side: reading the engine's logs and turning them into curves, statistics, claims, figures and
the HTML report (the analysis/ scripts the Snakemake rules call are thin wrappers over these modules)."""
