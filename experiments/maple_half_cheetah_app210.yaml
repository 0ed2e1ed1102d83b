# The MAPLE paper's Half Cheetah settings on the application's Half Cheetah as the original
# runs simulated it: experiments/maple_half_cheetah_app.yaml with the capsule masses and
# inertias of MuJoCo 2.1.0 (obstacles.mujoco210), which the runs had: MuJoCo 2.1.1 made
# them exact, and every body of the cheetah is a capsule.
name: maple_half_cheetah_app210
seed: 0
generations: 2000
env:
  id: matpg.envs.gegelati_app:GegelatiApp/HalfCheetah-v0
  max_steps: 1000
  kwargs:
    capsule_inertia: mujoco210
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
