# Smoke scale (seconds): MAPLE with tournament selection, 12 roots, 3 generations of
# 150-step episodes: long enough to meet the first obstacle (centred 4-5 m ahead; a
# forward gait touches it within about 100 steps: tests/integration/test_bad_inputs.py).
base: base.yaml
name: smoke_tourn_maple
generations: 3
env: {max_steps: 150}
graph: {algorithm: maple, n_roots: 12}
selection: {method: tournament}
evaluation: {episodes: 2, workers: 1, sims_per_worker: 32}
validation: {every: 2, episodes: 2}
