# matpg: every target creates and uses the project's own virtual environment (.venv).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
MATPG := $(VENV)/bin/matpg
CONFIG ?= experiments/laptop.yaml

.PHONY: install lock lint run test test-slow coverage train bench paper maple-curve study-two study-paper-two study-third-two study-onep-two study-label-free study-structure figures grid agent-figures clean \
	fig3 fig5 fig6 fig7 table1 table2 body-size single-obstacle-runs plain-runs five-obstacle-runs

# Installs the exact versions of requirements-lock.txt (the package's own ranges stay ranges
# for library users); moving the lock is a deliberate commit (make lock).
$(VENV)/.installed: pyproject.toml requirements-lock.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -c requirements-lock.txt -e '.[dev]'
	touch $@

install: $(VENV)/.installed

## lock: resolve the dependencies again into requirements-lock.txt (pins: requirements-lock.in)
lock: install
	$(PY) -m pip install --quiet pip-tools
	$(VENV)/bin/pip-compile --quiet --extra dev --strip-extras --no-emit-index-url \
	  --no-emit-find-links --no-emit-trusted-host -o requirements-lock.txt \
	  pyproject.toml requirements-lock.in

## lint: ruff (pyflakes, pycodestyle at 100 columns, import order, bugbear, ...)
lint: install
	$(VENV)/bin/ruff check matpg obstacles tests

## run: a small default training (the smoke config), written to results/smoke
run: install
	$(MATPG) train experiments/smoke.yaml --out results/smoke

## test: the test suite CI runs (slow studies excluded)
test: lint
	$(PY) -m pytest -q -m "not slow"

test-slow: install
	$(PY) -m pytest -q -m slow

coverage: install
	NUMBA_DISABLE_JIT=1 $(PY) -m pytest -q -m "not slow" tests/test_kernels.py

train: install
	$(MATPG) train $(CONFIG)

bench: install
	$(MATPG) bench

## paper: the paper's tables and figures reproducible from the authors' published data (fetched
## first, each file checked by SHA-256; where ../shared/reference holds them they are read there)
paper: install
	$(MATPG) reference fetch --only eurogp2026
	$(MATPG) stats --reference --out results/paper

## maple-curve: MAPLE paper settings on HalfCheetah-v5, 25 generations, against the original's curves
maple-curve: install
	$(MATPG) train experiments/maple_half_cheetah.yaml --out results/maple_half_cheetah_s0 --generations 25
	$(MATPG) stats --reference --out results/paper results/maple_half_cheetah_s0

## study-two: the four configurations on Wall and Down at laptop scale, then its tables and figures
study-two: install
	$(MATPG) ablate experiments/ablations/laptop_two_obstacles.yaml
	$(MATPG) stats results/laptop_two_obstacles --out results/laptop_two_obstacles/report

## study-paper-two: the paper-scale check, the four configurations at the paper's scale on Wall and Down
## for 51 generations (hours per run on two cores; resumable), then its report with the
## comparison to the original's all_data.csv
study-paper-two: install
	$(MATPG) ablate experiments/ablations/paper_two_obstacles.yaml
	$(MATPG) stats results/paper_two_obstacles --out results/paper_two_obstacles/report

## study-third-two: the first laptop-scale design, the four configurations on Wall and Down
## with a third of the paper's population, 15 generations, 3 seeds (about 5 hours on two
## cores; resumable), then its report with the Welch table
study-third-two: install
	$(MATPG) ablate experiments/ablations/third_two_obstacles.yaml
	$(MATPG) stats results/third_two_obstacles --out results/third_two_obstacles/report

## study-onep-two: the second laptop-scale design, the four configurations on Wall and Down
## with the paper's population and 1 episode per task, 11 generations, 3 seeds (about 6 hours
## on two cores; resumable), then its report with the Welch table
study-onep-two: install
	$(MATPG) ablate experiments/ablations/onep_two_obstacles.yaml
	$(MATPG) stats results/onep_two_obstacles/onep_lexi_* results/onep_two_obstacles/onep_tourn_* --out results/onep_two_obstacles/report

## study-label-free: lexicase without task labels (selection.cases: episodes), MATPG and MAPLE in
## the second laptop-scale design, beside its four configurations; then the six compared, the
## Welch test of label-free MATPG against each (resumable)
study-label-free: install
	$(MATPG) ablate experiments/ablations/onep_label_free.yaml
	$(MATPG) stats results/onep_two_obstacles --against "Lexi. ep. MATPG" --out results/onep_two_obstacles/report_label_free

## study-structure: lexicase MATPG observing the obstacle's structure (height, clearance, depth,
## floor gap) instead of its index, in the second laptop-scale design on Wall and Down
## (results/onep_structure; resumable); then compared with the configurations of
## results/onep_two_obstacles, the Welch test of the structure-observing MATPG against each;
## then both lexicase MATPGs' champions re-tested on the five obstacles (Jump, Stairs and Maze
## never trained on: the transfer)
study-structure: install
	$(MATPG) ablate experiments/ablations/onep_structure.yaml
	$(MATPG) stats results/onep_two_obstacles results/onep_structure --against "Lexi. MATPG (structure)" --out results/onep_structure/report
	$(MATPG) evaluate results/onep_structure $(wildcard results/onep_two_obstacles/onep_lexi_matpg_2obs_s*) --tests 0,1,2,3,4 --episodes 10 --out results/onep_structure/report/transfer.csv
	$(MATPG) stats results/onep_structure/report/transfer.csv --out results/onep_structure/report/transfer

## grid: the paper's multi-obstacle ablation (SCALE=paper|laptop|smoke), then Fig. 8 and Table 2
SCALE ?= laptop
grid: install
	$(MATPG) ablate experiments/ablations/$(SCALE)_grid.yaml
	$(MATPG) stats results/$(SCALE)_grid --out results/$(SCALE)_grid/report

## The paper's studies from matpg's own runs, SCALE=smoke|laptop|paper (smoke: minutes):
## each target trains what it needs (finished runs are kept, partial ones resume), re-tests
## the champions in the published CSV format (matpg evaluate --out) and writes its figures
## and tables to results/$(SCALE)_figures/<target>/ (matpg stats).
FIGS = results/$(SCALE)_figures
SINGLE = results/$(SCALE)_single_obstacle
PLAIN = results/$(SCALE)_plain_maple
GRID = results/$(SCALE)_grid
EPISODES_smoke = 2
EPISODES_laptop = 10
EPISODES_paper = 10
BODY_EPISODES_smoke = 2
BODY_EPISODES_laptop = 30
BODY_EPISODES_paper = 30
T1_EPISODES_smoke = 2
T1_EPISODES_laptop = 20
T1_EPISODES_paper = 100
SAC_SEEDS_smoke = 0 1
SAC_SEEDS_laptop = 0 1 2
SAC_SEEDS_paper = 0 1 2 3 4
SAC_OBSTACLES ?= 0

single-obstacle-runs: install
	$(MATPG) ablate experiments/ablations/$(SCALE)_single_obstacle.yaml --no-progress

plain-runs: install
	$(MATPG) ablate experiments/ablations/$(SCALE)_plain_maple.yaml --no-progress

five-obstacle-runs: install
	$(MATPG) ablate experiments/ablations/$(SCALE)_grid.yaml --only 5obs --no-progress

## fig3: plain Half Cheetah MAPLE agents on the 9 bodies (obstacles/body.py)
fig3: plain-runs
	mkdir -p $(FIGS)/fig3
	$(MATPG) evaluate $(PLAIN) --body all --episodes $(BODY_EPISODES_$(SCALE)) --out $(FIGS)/fig3/retest.csv
	$(MATPG) stats $(FIGS)/fig3/retest.csv --out $(FIGS)/fig3

## fig5: the single-obstacle study's curves, difficulty AUC and D
fig5: single-obstacle-runs
	$(MATPG) stats $(SINGLE) --out $(FIGS)/fig5

## fig6: the single-obstacle (and plain) champions re-tested on every obstacle
fig6: single-obstacle-runs plain-runs
	mkdir -p $(FIGS)/fig6
	$(MATPG) evaluate $(SINGLE) $(PLAIN) --tests 0,1,2,3,4 --episodes $(EPISODES_$(SCALE)) --out $(FIGS)/fig6/retest.csv
	$(MATPG) stats $(SINGLE) $(FIGS)/fig6/retest.csv --out $(FIGS)/fig6

## fig7: SAC (pip install 'matpg[sac]') next to the single-obstacle MAPLE runs
fig7: single-obstacle-runs
	for o in $(SAC_OBSTACLES); do for s in $(SAC_SEEDS_$(SCALE)); do \
	  $(MATPG) sac experiments/sac/$(SCALE)_sac.yaml --seed $$s --set "env.obstacles=[$$o]" \
	    --out results/$(SCALE)_sac/$(SCALE)_sac_obs$${o}_s$$s --no-progress || exit 1; \
	done; done
	$(MATPG) stats $(SINGLE) results/$(SCALE)_sac --out $(FIGS)/fig7

## table1: five-obstacle runs; first half from their logs, second half from their champions
## re-tested on every obstacle and on mixed episodes; D from the single-obstacle study
table1: five-obstacle-runs single-obstacle-runs
	mkdir -p $(FIGS)/table1
	$(MATPG) evaluate $(GRID)/*_5obs_s* --tests 0,1,2,3,4,01234 --episodes $(T1_EPISODES_$(SCALE)) --out $(FIGS)/table1/retest.csv
	$(MATPG) stats $(SINGLE) $(GRID)/*_5obs_s* $(FIGS)/table1/retest.csv --out $(FIGS)/table1

## table2: Welch test of Lexi. MATPG against the others, five obstacles (welch.csv)
table2: five-obstacle-runs
	$(MATPG) stats $(GRID)/*_5obs_s* --out $(FIGS)/table2

## body-size: Fig. 3 of the committed HalfCheetah champion (results/maple_half_cheetah_s0),
## with the default factors (1.2, 0.8) and gentler ones (1.1, 0.9) in results/body_size/gentle
body-size: install
	mkdir -p results/body_size
	$(MATPG) evaluate results/maple_half_cheetah_s0 --body all --episodes 30 --out results/body_size/retest.csv
	$(MATPG) stats results/body_size/retest.csv --out results/body_size
	mkdir -p results/body_size/gentle
	$(MATPG) evaluate results/maple_half_cheetah_s0 --body all --big 1.1 --small 0.9 --episodes 30 --out results/body_size/gentle/retest.csv
	$(MATPG) stats results/body_size/gentle/retest.csv --out results/body_size/gentle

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
