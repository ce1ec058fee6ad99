# uuvgen developer entry points. `make run` and `make test` set up everything on a fresh machine.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: install run test test-slow test-consumers test-wheel bench lint figures docs clean psins

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

run: $(STAMP)
	$(VENV)/bin/uuvgen generate missions/table3.yaml -o table3.h5 --force

test: $(STAMP)
	$(PY) -m pytest -q -n 2 -rs

test-slow: $(STAMP)
	$(PY) -m pytest -q -n 2 -m slow

# Each export loaded in its real consumer (evo, rosbags, pandas, gnss-ins-sim, Octave + PSINS);
# a consumer that is not installed is skipped with the reason and the install line
# (docs/guide/export.md#checked-in-the-consumers). Also part of `make test`.
test-consumers: $(STAMP)
	$(PY) -m pytest -q -rs -m consumer tests/test_consumers.py

# The wheel in a fresh venv, its dependencies installed from the index as a user's pip would
# (`make test` runs the same test with the dependencies shared, no index needed).
test-wheel: $(STAMP)
	UUVGEN_WHEEL_DEPS=1 $(PY) -m pytest -q -rs tests/test_packaging.py

bench: $(STAMP)
	$(PY) -m pip install -q -e '.[bench]'
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done
	@for b in benchmarks/batch_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

figures: $(STAMP)
	$(PY) docs/make_figures.py docs/figures

docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --site-dir site

lint: $(STAMP)
	$(VENV)/bin/ruff check uuvgen tests benchmarks
	$(VENV)/bin/mypy

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache table3.h5 site

# The PSINS toolbox (BSD-2, github.com/WangShanpeng/PSINS) for the tests that run it under GNU
# Octave (tests/test_psins_octave.py): its base/ folders and a psinsenvi.m in $(PSINS_ROOT).
# PSINS_GIT: a clone or fetched snapshot (bare or not) to take it from; default: a fresh clone.
PSINS_ROOT ?= .psins
PSINS_GIT  ?=
psins:
	@set -e; src="$(PSINS_GIT)"; \
	if [ -z "$$src" ]; then rm -rf .psins-src; git clone -q --depth 1 https://github.com/WangShanpeng/PSINS .psins-src; src=.psins-src; fi; \
	mkdir -p "$(PSINS_ROOT)"; git -C "$$src" archive HEAD base | tar -x -C "$(PSINS_ROOT)"; \
	root=$$(cd "$(PSINS_ROOT)" && pwd); \
	printf "function [rpath, dpath, mytestflag] = psinsenvi()\n\trpath = '%s';\n\tdpath = '%s/data/';\n\tmytestflag = 0;\n" "$$root" "$$root" > "$$root/psinsenvi.m"; \
	echo "PSINS $$(git -C "$$src" log -1 --format='%h %s') in $$root (the tests find it there, or at PSINS_ROOT)"
