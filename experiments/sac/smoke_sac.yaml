# Smoke scale (seconds): SAC on Wall with the smoke MAPLE runs' episodes (150 steps) and
# validation (generations 0, 2 and the last, 2 episodes), 3 blocks of 120 steps.
name: smoke_sac
seed: 0
generations: 3
steps_per_generation: 120
env:
  id: Obstacles/HalfCheetahObstacles-v0
  obstacles: [0]
  max_steps: 150
  kwargs: {ctrl_cost_weight: 0.0}
sac: {learning_starts: 100, batch_size: 32, net_arch: [32, 32], buffer_size: 10000}
validation: {every: 2, episodes: 2}
