# Seconds: a tiny MAPLE run on Gymnasium's HalfCheetah-v5 (what `make run` trains).
name: smoke
seed: 0
generations: 3
env:
  id: HalfCheetah-v5
  kwargs: {ctrl_cost_weight: 0.5}
  max_steps: 100
graph:
  algorithm: maple
  n_roots: 20
evaluation:
  episodes: 2
  sims_per_worker: 40
validation:
  every: 2
  episodes: 2
