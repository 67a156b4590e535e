# Two entry points: `make run` and `make test`. Both create the virtual
# environment in the checkout, install the project, and build the FMUs.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: run test build bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

build: $(STAMP)
	$(BIN)/crane build

run: build
	$(BIN)/crane run

test: build
	$(BIN)/python -m pytest

bench: build
	$(BIN)/python bench/bench_plant.py

clean:
	rm -rf $(VENV) fmus results
