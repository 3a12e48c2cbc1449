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
# CHOLMOD (scikit-sparse 0.4.16 over SuiteSparse) makes the simulator about 2x faster than SuperLU.
# Without SuiteSparse's header, `make install` as root on a machine with apt-get installs Debian's
# libsuitesparse-dev (FORCESPACE_APT=0 skips that); wherever CHOLMOD cannot be had, it prints the
# one command that gets it. A fake CHOLMOD_H path tries the path of a machine without it.
FORCESPACE_APT ?= 1
CHOLMOD_H ?= /usr/include/suitesparse/cholmod.h
APT_GET ?= apt-get
SKSPARSE := scikit-sparse==0.4.16

.PHONY: install cholmod run test test-slow bench lint format dry-run smoke report clean

install: $(STAMP)

$(STAMP): requirements.txt requirements.lock.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip==25.3
	$(PY) -m pip install --quiet -r requirements.txt -c requirements.lock.txt
	$(PY) -m pip install --quiet --no-deps -e .
	@$(MAKE) --no-print-directory cholmod
	touch $(STAMP)

# CHOLMOD alone (after installing SuiteSparse by hand); `make install` runs it too
cholmod:
	@test -x $(PY) || { echo "cholmod: no $(PY) yet; run make install"; exit 1; }
	@if ! [ -f $(CHOLMOD_H) ] && [ "$(FORCESPACE_APT)" != 0 ] && [ "$$(id -u)" = 0 ] \
	    && command -v $(firstword $(APT_GET)) >/dev/null; then \
	  echo "CHOLMOD: installing Debian's libsuitesparse-dev with apt-get (FORCESPACE_APT=0 skips this)"; \
	  (export DEBIAN_FRONTEND=noninteractive; $(APT_GET) update -qq \
	    && $(APT_GET) install -y -qq libsuitesparse-dev >/dev/null) \
	    || echo "CHOLMOD: apt-get could not install libsuitesparse-dev"; \
	fi
	@if [ -f $(CHOLMOD_H) ]; then \
	  if $(PY) -m pip install --quiet $(SKSPARSE) -c requirements.lock.txt; then \
	    echo "CHOLMOD: scikit-sparse 0.4.16 installed"; \
	  else echo "CHOLMOD: scikit-sparse failed to build; the simulator uses SuperLU; to retry:" \
	    "$(PY) -m pip install $(SKSPARSE) -c requirements.lock.txt"; fi; \
	else \
	  if [ "$$(id -u)" = 0 ]; then sudo=""; else sudo="sudo "; fi; \
	  if command -v apt-get >/dev/null; then \
	    get="$${sudo}apt-get update && $${sudo}apt-get install -y libsuitesparse-dev && make -C $(CURDIR) cholmod"; \
	  elif command -v dnf >/dev/null; then get="$${sudo}dnf install -y suitesparse-devel && make -C $(CURDIR) cholmod"; \
	  else get="install SuiteSparse (CHOLMOD headers and library), then make -C $(CURDIR) cholmod CHOLMOD_H=/path/to/cholmod.h"; fi; \
	  echo "CHOLMOD: not found ($(CHOLMOD_H)); the simulator uses SuperLU (slower); to get CHOLMOD: $$get"; \
	fi
	@# CHOLMOD on a tuned BLAS factorises 2-4x faster than on Debian's reference BLAS (supernodal,
	@# benchmarks/README.md): as root with apt-get, Debian's libopenblas0-serial (FORCESPACE_APT=0 skips)
	@blas='from forcespace.simulate.solver import cholmod_blas as b, optimised_blas as o; p = b()'; \
	if $(PY) -c "import sksparse.cholmod" 2>/dev/null && ! $(PY) -c "$$blas; raise SystemExit(not o(p))"; then \
	  if [ "$(FORCESPACE_APT)" != 0 ] && [ "$$(id -u)" = 0 ] && command -v $(firstword $(APT_GET)) >/dev/null; then \
	    echo "CHOLMOD: installing Debian's libopenblas0-serial (tuned BLAS; FORCESPACE_APT=0 skips this)"; \
	    (export DEBIAN_FRONTEND=noninteractive; $(APT_GET) update -qq \
	      && $(APT_GET) install -y -qq libopenblas0-serial >/dev/null) \
	      || echo "CHOLMOD: apt-get could not install libopenblas0-serial"; \
	  fi; \
	  $(PY) -c "$$blas; print('CHOLMOD: BLAS ' + p + ('' if o(p) else ' (reference BLAS, 2-4x slower;' \
	    ' to get a tuned one: apt-get install libopenblas0-serial as root)'))"; \
	fi

run: install
	$(VENV)/bin/snakemake --cores $(CORES)
	$(VENV)/bin/snakemake --report results/report.html
	@echo "figures: $(CURDIR)/results/figures/"
	@echo "report:  $(CURDIR)/results/report.html"

# tests run on every core (pytest-xdist); a test file's tests share one worker, so module fixtures
# (the smoke sweep, the SLURM cluster) are made once; the long tests get one worker more than the
# cores, as the SLURM tests mostly wait for the scheduler
TEST_WORKERS ?= $(CORES)
SLOW_WORKERS ?= $(shell echo $$(( $(CORES) + 1 )))
PYTEST := $(PY) -m pytest -q --dist loadfile --durations=12

test: install
	$(PYTEST) -n $(TEST_WORKERS) -m "not slow"

test-slow: install
	$(PYTEST) -n $(SLOW_WORKERS) -m slow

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

# the CI grid in its own working directory (sweeps/smoke.yaml's workdir), never in results/
smoke: install
	$(VENV)/bin/snakemake --cores $(CORES) --configfile sweeps/smoke.yaml
	@echo "smoke run: $(CURDIR)/.test/smoke/results"

report: install
	$(VENV)/bin/snakemake --report results/report.html
	@echo "report: $(CURDIR)/results/report.html"

clean:
	rm -rf results .snakemake
