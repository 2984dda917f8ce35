# The two commands of the README: `make run` (the main job) and `make test`.
# Both do the whole set-up first (tools/setup.sh: pinned venv, wheel fix, colcon build);
# the set-up is idempotent and takes about a second when nothing changed.
SHELL := /bin/bash
RUN_ARGS ?= --duration 200 --transient 50 --layout composed --jobs 2
SMOKE_ARGS ?= --duration 15 --transient 5 --layout composed --jobs 2
PYTEST_ARGS ?=
BENCH_ARGS ?=

.PHONY: setup test unit cov run smoke experiment bench

setup:
	@bash tools/setup.sh

test: setup
	@bash tools/with-env.sh python -m pytest -q $(PYTEST_ARGS) tests examples/pd_rate_law/tests

# The unit tests alone (pure cores, codecs, parameters; no process, no DDS): about 3 minutes.
unit: setup
	@bash tools/with-env.sh python -m pytest -q $(PYTEST_ARGS) tests/unit

# Coverage of the unit tests, with branches (configuration: pyproject.toml [tool.coverage]):
# a terminal report of the missed lines, and an HTML report in .coverage-data/html/index.html
# (.coverage-data/ is git-ignored). PYTEST_ARGS as for `make test`, e.g. PYTEST_ARGS='-k bag'.
# The package sources are symlink-installed, so the report names the files of the repository.
# The reports are written even when a test fails; the target then fails with pytest's status.
cov: setup
	@rm -rf .coverage-data && mkdir -p .coverage-data
	@status=0; bash tools/with-env.sh python -m coverage run -m pytest -q $(PYTEST_ARGS) tests/unit || status=$$?; \
	  bash tools/with-env.sh python -m coverage report --show-missing --skip-covered && \
	  bash tools/with-env.sh python -m coverage html && \
	  echo "cov: HTML report in .coverage-data/html/index.html"; exit $$status

# The paper's 18-run experiment through the ROS 2 node graph, recorded to MCAP, at full
# length (200 s records, statistics from 50 s): the composed layout, two runs at a time.
# Add --check-engine to compare its tables with the in-process experiment's afterwards.
run: setup
	@bash tools/with-env.sh python -m auv_sil.cli campaign $(RUN_ARGS)

# A short smoke campaign: the same 18 runs, 15 s records (statistics from 5 s), about 1 min.
smoke: setup
	@bash tools/with-env.sh python -m auv_sil.cli campaign $(SMOKE_ARGS)

# The same experiment in-process (no DDS), both disturbance modes, documented record length.
EXPERIMENT_ARGS ?=
experiment: setup
	@bash tools/with-env.sh python -m auv_sil.cli experiment $(EXPERIMENT_ARGS)

# Benchmarks (not tests): writes bench/results.json and prints a table (bench/README.md).
bench: setup
	@bash tools/with-env.sh python bench/run_bench.py $(BENCH_ARGS)
