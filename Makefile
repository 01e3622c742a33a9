# Quick start: `make run` (the main job) and `make test` (the whole test suite).
# Both create a virtual environment in .venv from pyproject.toml on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
DOCS_STAMP := $(VENV)/.docs-stamp
OUT ?= out
# Python writes its bytecode caches (gitignored __pycache__/) even where the environment says
# not to: without them every Python the suite starts (several hundred command-line children)
# compiles the package from source again, and pytest re-rewrites every test module's asserts
# in each worker (collection took 11 s instead of 5.6 s).
unexport PYTHONDONTWRITEBYTECODE

.PHONY: run reproduce test lint bench docs dist-check mutation clean clean-cache

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

# The main job: derived parameters, one point, a trajectory figure and the periodicity
# diagram of preset A (f 20-120 Hz, Gamma 0-30) with its figure, all into $(OUT)/.
run: $(STAMP)
	mkdir -p $(OUT)
	$(BIN)/wetgranular params --preset A
	$(BIN)/wetgranular point --preset A --f 60 --gamma 20
	$(BIN)/wetgranular trajectory --preset A --f 60 --gamma 20 --cycles 8 --figure $(OUT)/trajectory_A.png
	$(BIN)/wetgranular diagram --preset A --f 20:120:0.5 --gamma 0:30:0.05 --out $(OUT)/diagram_A.nc --figure $(OUT)/diagram_A.png
	$(BIN)/wetgranular boundaries $(OUT)/diagram_A.nc

reproduce: $(STAMP)
	$(BIN)/wetgranular reproduce --out $(OUT)/reproduce

test: $(STAMP)
	$(BIN)/python -m pytest -n auto --dist worksteal

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check src tests benchmarks

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	for b in benchmarks/bench_*.py; do $(BIN)/python $$b || exit 1; done

$(DOCS_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,docs,dist]'
	touch $(DOCS_STAMP)

# The documentation site: offline, every warning an error, the gallery and the notebook
# pages executed; open docs/_build/html/index.html.
docs: $(DOCS_STAMP)
	$(BIN)/sphinx-build -W --keep-going -E -b html docs docs/_build/html

# Build the sdist and the wheel, install the wheel into a clean venv, run the command there.
dist-check: $(DOCS_STAMP)
	bash .ci/dist-check

# Mutation testing (slow, not part of .ci/run): report in $(OUT)/mutation/report.md.
# MUTATION_ARGS, e.g. "--group pure" or "--only params,theory"; the default is the run of
# docs/mutation-report.md: every pure-Python mutant, a deterministic 20 % of the kernels' (about an hour).
MUTATION_ARGS ?= --sample-kernels 0.2
mutation: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,mutation]'
	$(BIN)/python tools/mutation.py --out $(OUT)/mutation $(MUTATION_ARGS)

# numba's cache is keyed on each cached function's own file: clear it after editing src/.../core
clean-cache:
	find src -name '*.nbi' -delete -o -name '*.nbc' -delete

clean:
	rm -rf $(VENV) $(OUT) docs/_build docs/auto_examples docs/api/generated docs/sg_execution_times.rst
