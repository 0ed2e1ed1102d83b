# matpg: every target creates and uses the project's own virtual environment (.venv).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
MATPG := $(VENV)/bin/matpg
CONFIG ?= experiments/laptop.yaml

.PHONY: install run test test-slow coverage train bench paper maple-curve study-two study-paper-two study-third-two figures grid agent-figures clean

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

## study-paper-two: issue 8's check, the four configurations at the paper's scale on Wall and Down
## for 51 generations (hours per run on two cores; resumable), then its report with the
## comparison to the original's all_data.csv
study-paper-two: install
	$(MATPG) ablate experiments/ablations/paper_two_obstacles.yaml
	$(MATPG) stats results/paper_two_obstacles --out results/paper_two_obstacles/report

## study-third-two: issue 8's redesigned laptop study, the four configurations on Wall and Down
## with a third of the paper's population, 15 generations, 3 seeds (about 5 hours on two
## cores; resumable), then its report with the Welch table
study-third-two: install
	$(MATPG) ablate experiments/ablations/third_two_obstacles.yaml
	$(MATPG) stats results/third_two_obstacles --out results/third_two_obstacles/report

## grid: the paper's multi-obstacle ablation (SCALE=paper|laptop|smoke), then Fig. 8 and Table 2
SCALE ?= laptop
grid: install
	$(MATPG) ablate experiments/ablations/$(SCALE)_grid.yaml
	$(MATPG) stats results/$(SCALE)_grid --out results/$(SCALE)_grid/report

## figures: tables and figures of any run folders (RUNS="folder ...")
figures: install
	$(MATPG) stats $(RUNS) --out $(or $(OUT),results/report)

## agent-figures: read, export and film an agent (AGENT=champion.npz, AGENT_OUT=folder, one
## decision trace and video (whole episode) per obstacle of AGENT_OBSTACLES, seed 0; the picture needs
## Graphviz's dot, apt-get install graphviz; the videos an offscreen GL, MUJOCO_GL=egl|osmesa)
AGENT ?= results/paper_two_obstacles/paper_lexi_matpg_2obs_s0/champion.npz
AGENT_OUT ?= results/agent_lexi_matpg_2obs
AGENT_OBSTACLES ?= 0 1
agent-figures: install
	mkdir -p $(AGENT_OUT)
	$(MATPG) show $(AGENT) --usage 10 --graph $(AGENT_OUT)/graph.png > $(AGENT_OUT)/agent.txt
	$(MATPG) show $(AGENT) --graph $(AGENT_OUT)/graph.svg > /dev/null
	$(MATPG) show $(AGENT) --latex > $(AGENT_OUT)/formulas.tex
	$(MATPG) export $(AGENT) --out $(AGENT_OUT)/agent.py
	$(MATPG) export $(AGENT) --out $(AGENT_OUT)/agent.c
	for o in $(AGENT_OBSTACLES); do \
	  $(MATPG) show $(AGENT) --trace $(AGENT_OUT)/trace_obstacle$$o.csv --obstacles $$o --seed 0 \
	    | sed -n '/^which path acts/,$$p' >> $(AGENT_OUT)/agent.txt || exit 1; \
	  MUJOCO_GL=$${MUJOCO_GL:-egl} $(MATPG) render $(AGENT) --obstacles $$o --seed 0 \
	    --out $(AGENT_OUT)/episode_obstacle$$o.mp4 || exit 1; \
	done

clean:
	rm -rf $(VENV) .pytest_cache
