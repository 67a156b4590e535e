# Two entry points: `make run` and `make test`. Both create the virtual
# environment in the checkout, install the project, and build the FMUs.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: run test lint build bench clean system-packages golden

# setuptools >= 77 in the environment: the packaging test builds the project without isolation;
# below 81, whose setuptools drops pkg_resources, which sofirpy 1.0.2 imports without declaring it.
# setuptools' build backend prints a notice about editable installs on every install: the
# install step silences Python warnings so that the result is not buried under it
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip "setuptools>=77,<81"
	PYTHONWARNINGS=ignore $(BIN)/python -m pip install --quiet -e ".[test,libcosim,ecos,sweep,docs]"
	touch $(STAMP)

build: $(STAMP)
	$(BIN)/crane build

# ruff (pyflakes, bugbear, isort, complexity), mypy, the import layers (import-linter) and the
# docs site (a broken link or a page missing from the nav fails), all configured in pyproject.toml
# and mkdocs.yml
lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/mypy
	$(BIN)/lint-imports
	$(BIN)/mkdocs build --strict --quiet --site-dir $(VENV)/site

run: build
	$(BIN)/crane run

test: build system-packages
	$(BIN)/python -m pytest

bench: build system-packages
	for b in plant controller planner closed_loop libcosim endurance sweep fmi3; do \
		$(BIN)/python bench/bench_$$b.py || exit 1; done

# ecos (ecospy, the interop tests) loads libtbb.so.12: install the Debian package when the
# dynamic linker does not know it.  CI runs as root without sudo; elsewhere the step may fail,
# and then only the ecos tests skip (they say why).
system-packages:
	@{ ldconfig -p || /sbin/ldconfig -p; } 2>/dev/null | grep -q 'libtbb\.so\.12' || \
		{ apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libtbb12; } || \
		echo "warning: could not install libtbb12 (needed by ecos); the ecos tests will be skipped"

# rewrite tests/golden from the FMUs in fmus/ (a deliberate change of results)
golden: build
	$(BIN)/python -m tests.golden

clean:
	rm -rf $(VENV) fmus results
