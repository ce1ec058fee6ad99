# uuvgen developer entry points. `make run` and `make test` set up everything on a fresh machine.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: install run test test-slow test-consumers test-wheel bench lint figures docs clean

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
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

figures: $(STAMP)
	$(PY) docs/make_figures.py docs/figures

docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --site-dir site

lint: $(STAMP)
	$(VENV)/bin/ruff check uuvgen tests benchmarks
	$(VENV)/bin/mypy

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache table3.h5 site
