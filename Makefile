# forcespace: `make run` and `make test` do all set-up on a fresh machine.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
CORES ?= 2
# one core per job: CHOLMOD's OpenMP threads spin on a busy core (see README)
export OMP_THREAD_LIMIT ?= 1
export OMP_NUM_THREADS ?= 1
export OPENBLAS_NUM_THREADS ?= 1
export MKL_NUM_THREADS ?= 1
export NUMBA_CACHE_DIR ?= $(CURDIR)/.cache/numba
export MPLBACKEND ?= Agg
export LD_LIBRARY_PATH := $(CURDIR)/$(VENV)/lib:$(LD_LIBRARY_PATH)

.PHONY: install run test test-slow bench lint format dry-run smoke report clean

install: $(STAMP)

$(STAMP): requirements.txt requirements.lock.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip==25.3
	$(PY) -m pip install --quiet -r requirements.txt -c requirements.lock.txt
	$(PY) -m pip install --quiet --no-deps -e .
	@# CHOLMOD when Debian's libsuitesparse-dev is there; SuperLU otherwise (the log of every run says which)
	@if [ -f /usr/include/suitesparse/cholmod.h ]; then \
	  $(PY) -m pip install --quiet scikit-sparse==0.4.16 -c requirements.lock.txt \
	    && echo "CHOLMOD: scikit-sparse 0.4.16 installed" \
	    || echo "CHOLMOD: scikit-sparse failed to build; the simulator uses SuperLU"; \
	else echo "CHOLMOD: libsuitesparse-dev not found; the simulator uses SuperLU"; fi
	touch $(STAMP)

run: install
	$(VENV)/bin/snakemake --cores $(CORES)

test: install
	$(PY) -m pytest -q -m "not slow"

test-slow: install
	$(PY) -m pytest -q -m slow

bench: install
	$(PY) -m pip install --quiet -r benchmarks/requirements.txt -c requirements.lock.txt \
	  || echo "bench: benchmark-only packages (freud) not installed; peer comparisons will be skipped"
	$(PY) benchmarks/run_all.py

lint: install
	$(VENV)/bin/ruff check src tests workflow benchmarks
	$(VENV)/bin/snakefmt --check Snakefile workflow/rules
	$(VENV)/bin/snakemake --lint

format: install
	$(VENV)/bin/ruff check --fix src tests workflow benchmarks
	$(VENV)/bin/ruff format src tests workflow benchmarks
	$(VENV)/bin/snakefmt Snakefile workflow/rules

dry-run: install
	$(VENV)/bin/snakemake -n --quiet

smoke: install
	$(VENV)/bin/snakemake --cores $(CORES) --configfile sweeps/smoke.yaml

report: install
	$(VENV)/bin/snakemake --report report.html

clean:
	rm -rf results .snakemake
