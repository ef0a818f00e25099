# `make test` and `make reports` set up .venv on first use (Python 3.11, torch pinned to the CPU build).
VENV   ?= .venv
PYTHON ?= python3
STAMP  := $(VENV)/.installed

.PHONY: install test test-fast lint reports clean-venv mutants mutants-save

install: $(STAMP)

$(STAMP): pyproject.toml constraints.txt examples/qdp-aim/pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -c constraints.txt torch==2.13.0
	$(VENV)/bin/pip install -q -c constraints.txt -e ".[test]"
	# the example plugin (docs/plugins.md): tests/test_plugins.py runs it through entry points
	$(VENV)/bin/pip install -q --no-deps -e examples/qdp-aim
	touch $@

test: $(STAMP) lint
	$(VENV)/bin/python -m pytest -q

test-fast: $(STAMP)
	$(VENV)/bin/python -m pytest -q -m "not slow"

lint: $(STAMP)
	$(VENV)/bin/ruff check qdp tests analysis scripts examples
	$(VENV)/bin/snakemake --lint  # its rule/def regexes also match comments and messages in rules/*.smk

# the rules call `qdp`, so the venv's bin goes first on PATH
reports: $(STAMP)
	PATH="$(abspath $(VENV))/bin:$$PATH" snakemake -j2 reports/all

clean-venv:
	rm -rf $(VENV)

# mutation score of the algorithm modules (docs/testing.md); niced: it may run beside a study
# (it goes on from the verdicts saved in results/mutation/; `make mutants-save` saves them there, to commit).
# One test process by default; `make mutants MUTANT_CHILDREN=2` on an otherwise idle 2-core machine.
MUTANT_CHILDREN ?= 1
mutants: $(STAMP)
	$(VENV)/bin/pip install -q -c constraints.txt -e ".[mutation]"
	scripts/mutation_state.sh restore
	OMP_NUM_THREADS=1 nice -n 10 $(VENV)/bin/mutmut run --max-children $(MUTANT_CHILDREN); status=$$?; \
	    scripts/mutation_state.sh save; exit $$status
	$(VENV)/bin/python scripts/mutation_score.py

mutants-save:
	scripts/mutation_state.sh save
