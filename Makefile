# matpg: every target creates and uses the project's own virtual environment (.venv).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
MATPG := $(VENV)/bin/matpg
CONFIG ?= experiments/laptop.yaml

.PHONY: install run test test-slow coverage train bench clean

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $@

install: $(VENV)/.installed

## run: a small default training (the smoke config), written to results/smoke
run: install
	$(MATPG) train experiments/smoke.yaml --out results/smoke

## test: the test suite CI runs (slow studies excluded)
test: install
	$(PY) -m pytest -q -m "not slow"

test-slow: install
	$(PY) -m pytest -q -m slow

coverage: install
	NUMBA_DISABLE_JIT=1 $(PY) -m pytest -q -m "not slow" tests/test_kernels.py

train: install
	$(MATPG) train $(CONFIG)

bench: install
	$(MATPG) bench

clean:
	rm -rf $(VENV) .pytest_cache
