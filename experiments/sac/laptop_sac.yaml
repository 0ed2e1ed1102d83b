# Laptop scale: SAC (stable-baselines3 defaults, learning_starts 10000) on one obstacle,
# validated as the laptop single-obstacle MAPLE runs (generations 0, 10, 20, 30, 39; 5
# episodes of 1000 steps): 40 blocks of 2500 steps, 100k steps in all (MAPLE's laptop runs
# take about 100 times more environment steps).
name: laptop_sac
seed: 0
generations: 40
steps_per_generation: 2500
env:
  id: Obstacles/HalfCheetahObstacles-v0
  obstacles: [0]
  max_steps: 1000
  kwargs: {ctrl_cost_weight: 0.0}
validation: {every: 10, episodes: 5}
