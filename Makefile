# Two entry points for users (see README.md):
#   make demo   -- set up .venv if needed, run the default scene and draw it
#   make test   -- set up .venv if needed, run the test suite (in parallel)
#   make test-fast -- the tests that start neither LAMMPS nor a process (docs/developer/testing.md)
# Everything installs from requirements.lock (exact pins) into .venv.

PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
OUT    ?= results/default

.PHONY: demo test test-fast lint venv clean-venv bench study report docs

venv: $(STAMP)

$(STAMP): requirements.lock pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade "pip==26.3" "setuptools==80.9.0"
	$(BIN)/python -m pip install --quiet -r requirements.lock
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	@touch $(STAMP)

demo: $(STAMP)
	$(BIN)/epd demo -o $(OUT)

# pytest-xdist workers (auto: one per physical core); tests sharing a module fixture stay on one worker
# (--dist loadgroup; tests/conftest.py groups them and schedules the long modules first)
TEST_WORKERS ?= auto
XDIST := -n $(TEST_WORKERS) --dist loadgroup
# the fast tier: what starts neither LAMMPS nor a process, and is not slow (the markers: tests/conftest.py)
FAST  := not (lammps or subprocess or mpi or slow)

# the test command: lint and type check first (seconds), then the whole suite
test: lint
	$(BIN)/python -m pytest $(XDIST) $(PYTEST_ARGS)

test-fast: $(STAMP)
	$(BIN)/python -m pytest $(XDIST) -m "$(FAST)" $(PYTEST_ARGS)

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/mypy

bench: $(STAMP)
	@for b in benchmarks/bench_*.py; do echo "== $$b"; nice $(BIN)/python $$b || exit 1; done

# the accuracy study's reduced version (docs/studies/accuracy.md); the full one: accuracy_study.py --full -j 2
study: $(STAMP)
	nice $(BIN)/python benchmarks/accuracy_study.py --reduced

# the reproduction report (docs/reproduction.md) from the runs of config/report.yaml (docs/studies/reproduction-report.md)
report: $(STAMP)
	nice $(BIN)/snakemake report --profile workflow/profiles/local --configfile config/report.yaml

# the documentation site (docs/, Sphinx + MyST) into docs/_build/html: warnings are errors, every reference must
# resolve (-n), and the linkcheck builder checks the links to files of the repository (web links are not fetched)
docs: $(STAMP)
	$(BIN)/sphinx-build -W --keep-going -n -q -b html -d docs/_build/doctrees docs docs/_build/html
	$(BIN)/sphinx-build -W --keep-going -n -q -b linkcheck -d docs/_build/doctrees docs docs/_build/linkcheck

clean-venv:
	rm -rf $(VENV)
