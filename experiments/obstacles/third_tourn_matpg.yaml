# A third of the paper's population (500 roots; the paper has 1500), otherwise paper scale:
# MATPG with tournament selection, 3 episodes of 1000 steps per task.
base: base.yaml
name: third_tourn_matpg
graph: {algorithm: matpg, n_roots: 500}
selection: {method: tournament}
