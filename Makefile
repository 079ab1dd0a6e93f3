# Two entry points (see README): `make demo` and `make test`. Both create ./.venv first.
PYTHON ?= python3.11
VENV   ?= .venv
BIN     = $(VENV)/bin
CORES  ?= 2

.PHONY: demo test lint pytest e2e wheel-e2e venv clean docs-tables docs-tables-check

$(BIN)/sts: pyproject.toml
	@command -v $(PYTHON) >/dev/null || { echo "need $(PYTHON) (set PYTHON=...)"; exit 1; }
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,opensim]'
	touch $(BIN)/sts

venv: $(BIN)/sts

## The main job: the whole workflow on the built-in demo cohort, ending in the report.
demo: venv
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/snakemake --cores $(CORES)
	@echo "report: results/report/index.html"

## After `make demo`: rewrite docs/results.md's demo tables from results/ (sts docs-tables --help).
## The CI cohort's tables: results/ci and config/ci.yaml; the whole cohort's: results/cohort.
DOCS_RESULTS ?= results
DOCS_CONFIG  ?= config/config.yaml
DOCS_RAW     ?= raw
docs-tables: venv
	$(BIN)/sts -q docs-tables --results $(DOCS_RESULTS) --raw $(DOCS_RAW) --config $(DOCS_CONFIG) docs/results.md

## Compare (not rewrite) the tables of a config with its results tree; exit 3 when they differ.
docs-tables-check: venv
	$(BIN)/sts -q docs-tables --check --results $(DOCS_RESULTS) --raw $(DOCS_RAW) --config $(DOCS_CONFIG) docs/results.md

## The whole test suite: linters, pytest, and an end-to-end run of the small CI cohort.
test: venv lint pytest e2e

lint: venv
	$(BIN)/ruff check sts_pipeline tests benchmarks
	$(BIN)/ruff format --check sts_pipeline tests benchmarks
	$(BIN)/snakefmt --check Snakefile workflow/
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/snakemake --lint --cores 1

## pytest on $(PYTEST_WORKERS) workers (pytest-xdist): the tests that share a module- or
## session-scoped fixture on one worker, the slow units first (tests/conftest.py).
## `make pytest PYTEST_WORKERS=0` runs it in one process; a single file runs plainly with pytest;
## PYTEST_ARGS adds options (e.g. PYTEST_ARGS=--durations=10).
PYTEST_WORKERS ?= $(CORES)
pytest: venv
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/python -m pytest \
	    -n $(PYTEST_WORKERS) --dist loadgroup --no-loadscope-reorder $(PYTEST_ARGS)

e2e: venv
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/snakemake --cores $(CORES) --configfile config/ci.yaml
	test -s results/ci/report/index.html && test -s results/ci/report/summary.csv
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/snakemake --cores 1 --configfile config/ci.yaml --report results/ci/snakemake_report.html
	test -s results/ci/snakemake_report.html
	$(BIN)/sts -q docs-tables --check --results results/ci --config config/ci.yaml docs/results.md
	STS_E2E_CONFIG=config/ci.yaml PATH="$(abspath $(BIN)):$$PATH" $(BIN)/python -m pytest tests/workflow/test_e2e_rerun.py tests/workflow/test_check.py \
	    'tests/io/test_trial.py::test_every_sagittal_output_of_a_run_passes[results/ci]' tests/doctables/test_truth_tables.py

## The CI cohort with the package installed from its wheel, not the editable checkout: the
## package data (marker-set maps, body tables) must be inside the wheel (issue 28).
WHEEL_DIR = build/wheel-e2e
wheel-e2e: venv
	rm -rf $(WHEEL_DIR) results/ci-wheel
	$(BIN)/python -m pip wheel --quiet --no-deps --no-build-isolation --wheel-dir $(WHEEL_DIR) .
	$(BIN)/python -m pip install --quiet --no-deps --target $(WHEEL_DIR)/site $(WHEEL_DIR)/sts_pipeline-*.whl
	cd /tmp && PYTHONPATH=$(abspath $(WHEEL_DIR))/site $(abspath $(BIN))/python -c \
	    "import sts_pipeline, sys; f = sts_pipeline.__file__; print(f); sys.exit('$(abspath $(WHEEL_DIR))/site' not in f)"
	PYTHONPATH=$(abspath $(WHEEL_DIR))/site PATH="$(abspath $(WHEEL_DIR))/site/bin:$(abspath $(BIN)):$$PATH" \
	    $(BIN)/snakemake --cores $(CORES) --configfile config/ci.yaml --config results_dir=results/ci-wheel
	test -s results/ci-wheel/report/index.html && test -s results/ci-wheel/report/summary.csv

clean:
	rm -rf results logs raw/demo raw/ci .snakemake build .numba-cache
