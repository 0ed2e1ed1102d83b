# The paper's population (1000 roots), 1 episode of 1000 steps of the mixed task (the paper
# has 3): MAPLE with tournament selection. The second laptop-scale design: a large random
# start at a third of the paper's cost per generation.
base: base.yaml
name: onep_tourn_maple
graph: {algorithm: maple, n_roots: 1000}
selection: {method: tournament}
evaluation: {episodes: 1}
