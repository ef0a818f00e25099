# Conda environment for `snakemake --use-conda` (optional; `make install` builds .venv instead).
channels: [conda-forge]
dependencies:
  - python=3.11
  - pip
  - pip:
      - -c constraints.txt
      - -e .
