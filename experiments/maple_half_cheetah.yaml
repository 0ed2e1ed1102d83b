# The MAPLE paper's Half Cheetah settings (GECCO 2025, exported_params.half_cheetah.MAPLE):
# 1000 roots, 3 episodes of 1000 steps, 20 evaluations at most, validation every 50
# generations on 20 episodes, reward = forward velocity - 0.5 * sum(action^2).
name: maple_half_cheetah
seed: 0
generations: 2000
env:
  id: HalfCheetah-v5
  kwargs: {ctrl_cost_weight: 0.5}
  max_steps: 1000
graph:
  algorithm: maple
  n_roots: 1000
evaluation:
  episodes: 3
  max_evaluations: 20
  workers: 0
  sims_per_worker: 128
validation:
  every: 50
  episodes: 20
