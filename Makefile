# cereal3d: two commands. `make run` sets up and runs the demo batch; `make test` sets up and runs the tests.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.cereal3d-installed
CORES  ?= 2

.PHONY: setup system run test lint format bench clean config-docs

setup: system $(STAMP)

system:
	@PYTHON=$(PYTHON) tools/install_system_packages.sh

# Re-installs only when the pins or the package metadata change, so a second run is instant.
$(STAMP): requirements.txt pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip==26.3
	$(BIN)/python -m pip install -q -r requirements.txt
	$(BIN)/python -m pip install -q --no-deps -e .
	touch $(STAMP)

run: setup
	$(BIN)/snakemake --cores $(CORES) --keep-going

test: setup
	XDG_CACHE_HOME=$(CURDIR)/.pytest_cache/xdg $(BIN)/python -m pytest

lint: setup
	$(BIN)/snakemake --lint
	$(BIN)/snakefmt --check Snakefile rules

format: setup
	$(BIN)/snakefmt Snakefile rules

# `make bench` runs every self-contained benchmark; `make bench BENCH="tiller_traits --tillers 6"` one.
bench: setup
	$(BIN)/python -m bench $(BENCH)

# docs/validation.md from the last run's results/validation/ and benchmarks/.
.PHONY: validation
validation: setup
	$(BIN)/python tools/write_validation.py $(if $(RERUN),--rerun $(RERUN))

# config/README.md is generated from the schema (descriptions and defaults of every key).
config-docs: setup
	$(BIN)/python tools/config_docs.py

clean:
	rm -rf results logs benchmarks .snakemake
