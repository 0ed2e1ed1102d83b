name: laptop_sac
seed: 2
generations: 40
steps_per_generation: 2500
env:
  id: Obstacles/HalfCheetahObstacles-v0
  kwargs:
    ctrl_cost_weight: 0.0
  max_steps: 1000
  obstacles:
  - 0
  backend: auto
sac:
  learning_rate: 0.0003
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  net_arch:
  - 256
  - 256
  threads: 1
validation:
  every: 10
  episodes: 5
