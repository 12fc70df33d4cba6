# drillsim: `make all` reproduces the results, `make test` runs the test suite.
# Needs only Python >= 3.11 with pip; everything else is installed into .venv.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

# Single-threaded BLAS: on 2 shared cores OpenBLAS threads slow the modal analysis 7-10x
# (BENCHMARKS.md); parallelism comes from running jobs side by side. Override from the
# environment if wanted.
export OPENBLAS_NUM_THREADS ?= 1

.PHONY: all install test bench clean-venv

# The whole study with the default config (a few minutes on 2 cores): README "Pipeline".
all: install
	$(BIN)/snakemake --cores 2 all

# Re-install only when the venv is missing or pyproject.toml changed.
install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -e '.[test]'
	touch $@

test: install
	$(BIN)/pytest -q

bench: install
	@for script in benchmarks/bench_*.py; do \
		echo "== $$script"; $(BIN)/python $$script || exit 1; \
	done

clean-venv:
	rm -rf $(VENV)
