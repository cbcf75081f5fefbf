# Shopfloor: the two commands a newcomer needs are `make demo` and `make test`.
# Each sets up what it needs on first use (the virtual environment in .venv/,
# including the llama-cpp-python build with portable CPU flags).
SHELL := /bin/bash
.SHELLFLAGS := -o pipefail -c
# pip warns about every missing local index folder this machine's pip config names: hide that noise.
QUIET := 2>&1 | { grep -v "WARNING: Location '" || true; }
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# The default native llama.cpp build crashes on this machine's CPU (AMX): build portably.
export CMAKE_ARGS ?= -DGGML_NATIVE=OFF -DGGML_AVX2=ON -DGGML_FMA=ON -DGGML_F16C=ON
export LITELLM_LOCAL_MODEL_COST_MAP := True

.PHONY: demo test venv train-venv lock lock-train schema clean-venv

venv: $(STAMP)

$(STAMP): requirements.lock pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --require-hashes -r requirements.lock $(QUIET)
	$(BIN)/python -m pip install -q --no-deps -e . $(QUIET)
	touch $(STAMP)

# The training extra (`shopfloor finetune`), from its hashed lock, on top of the runtime.
train-venv: $(VENV)/.installed-train

$(VENV)/.installed-train: $(STAMP) requirements-train.lock
	$(BIN)/python -m pip install -q --require-hashes -r requirements-train.lock $(QUIET)
	touch $@

demo: $(STAMP)
	$(BIN)/shopfloor demo

test: $(STAMP)
	$(BIN)/python -m pytest $(PYTEST_ARGS)

# ruff (lint and format) and mypy, configured in pyproject.toml; CI runs them before the tests.
lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

schema: $(STAMP)
	$(BIN)/shopfloor schema > schemas/plant.schema.json

# Regenerate the hashed lockfile after changing pyproject.toml dependencies.
lock:
	uv pip compile pyproject.toml --extra test --generate-hashes --python-version 3.11 \
	  --python-platform x86_64-unknown-linux-gnu -o requirements.lock

# Regenerate the training lock after changing requirements-train.txt (pyproject's `train`),
# with requirements.lock's versions; torch is the CPU build (this machine's /opt/wheels).
lock-train:
	uv pip compile requirements-train.txt --constraint requirements.lock --generate-hashes \
	  --python-version 3.11 --python-platform x86_64-unknown-linux-gnu --find-links /opt/wheels \
	  --no-annotate --custom-compile-command "make lock-train" -o requirements-train.lock

clean-venv:
	rm -rf $(VENV)
