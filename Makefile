# matpg: every target creates and uses the project's own virtual environment (.venv).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
MATPG := $(VENV)/bin/matpg
CONFIG ?= experiments/laptop.yaml

.PHONY: install run test test-slow coverage train bench paper maple-curve study-two figures grid clean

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

## paper: the paper's tables and figures reproducible from the authors' published data
paper: install
	$(MATPG) stats --reference --out results/paper

## maple-curve: MAPLE paper settings on HalfCheetah-v5, 25 generations, against the original's curves
maple-curve: install
	$(MATPG) train experiments/maple_half_cheetah.yaml --out results/maple_half_cheetah_s0 --generations 25
	$(MATPG) stats --reference --out results/paper results/maple_half_cheetah_s0

## study-two: the four configurations on Wall and Down at laptop scale, then its tables and figures
study-two: install
	$(MATPG) ablate experiments/ablations/laptop_two_obstacles.yaml
	$(MATPG) stats results/laptop_two_obstacles --out results/laptop_two_obstacles/report

## grid: the paper's multi-obstacle ablation (SCALE=paper|laptop|smoke), then Fig. 8 and Table 2
SCALE ?= laptop
grid: install
	$(MATPG) ablate experiments/ablations/$(SCALE)_grid.yaml
	$(MATPG) stats results/$(SCALE)_grid --out results/$(SCALE)_grid/report

## figures: tables and figures of any run folders (RUNS="folder ...")
figures: install
	$(MATPG) stats $(RUNS) --out $(or $(OUT),results/report)

clean:
	rm -rf $(VENV) .pytest_cache
