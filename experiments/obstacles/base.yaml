# The EuroGP 2026 obstacle benchmark, paper scale (the authors' obs-tests parameter files):
# 2000 generations, 3 episodes of 1000 steps per obstacle per generation, 5 validation
# episodes per case every 50 generations, forward-velocity reward without control cost.
# Files next to this one set the algorithm and selection, and their scale.
seed: 0
generations: 2000
env:
  id: Obstacles/HalfCheetahObstacles-v0
  max_steps: 1000
  obstacles: [0, 1, 4, 2, 3]   # easiest first: Wall, Down, Maze, Jump, Stairs
  kwargs: {ctrl_cost_weight: 0.0}
evaluation:
  episodes: 3
  max_evaluations: 20
  workers: 0
  sims_per_worker: 128
validation:
  every: 50
  episodes: 5
