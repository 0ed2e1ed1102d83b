# Laptop scale (10 to 16 minutes on two cores for two obstacles): MAPLE with
# tournament selection, 100 roots, 40 generations, validation every 10.
base: base.yaml
name: laptop_tourn_maple
generations: 40
graph: {algorithm: maple, n_roots: 100}
selection: {method: tournament}
validation: {every: 10, episodes: 5}
