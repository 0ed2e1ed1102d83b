# Smoke scale (seconds): MATPG with lexicase selection, 18 roots, 3 generations of
# 60-step episodes.
base: base.yaml
name: smoke_lexi_matpg
generations: 3
env: {max_steps: 60}
graph: {algorithm: matpg, n_roots: 18}
selection: {method: lexicase}
evaluation: {episodes: 2, workers: 1, sims_per_worker: 32}
validation: {every: 2, episodes: 2}
