# The paper's population (1500 roots), 1 episode of 1000 steps per task (the paper has 3):
# MATPG with lexicase selection. The second laptop-scale design: a large random start at a
# third of the paper's cost per generation.
base: base.yaml
name: onep_lexi_matpg
graph: {algorithm: matpg, n_roots: 1500}
selection: {method: lexicase}
evaluation: {episodes: 1}
