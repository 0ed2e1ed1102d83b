# A third of the paper's population (333 roots; the paper has 1000), otherwise paper scale:
# MAPLE with tournament selection, 3 episodes of 1000 steps per task.
base: base.yaml
name: third_tourn_maple
graph: {algorithm: maple, n_roots: 333}
selection: {method: tournament}
