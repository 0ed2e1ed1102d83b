# Minutes on a laptop: MAPLE on HalfCheetah-v5 with the original's reward, scaled down.
name: laptop
seed: 0
generations: 30
env:
  id: HalfCheetah-v5
  kwargs: {ctrl_cost_weight: 0.5}
  max_steps: 1000
graph:
  algorithm: maple
  n_roots: 200
evaluation:
  episodes: 3
  workers: 0
  sims_per_worker: 100
validation:
  every: 10
  episodes: 5
