# Paper scale: SAC (stable-baselines3 defaults, learning_starts 10000) on one obstacle,
# validated as the paper's single-obstacle MAPLE runs (every 50 generations and at the
# last, 5 episodes of 1000 steps): 2000 blocks of 1000 steps, 2M steps in all.
name: paper_sac
seed: 0
generations: 2000
steps_per_generation: 1000
env:
  id: Obstacles/HalfCheetahObstacles-v0
  obstacles: [0]
  max_steps: 1000
  kwargs: {ctrl_cost_weight: 0.0}
validation: {every: 50, episodes: 5}
