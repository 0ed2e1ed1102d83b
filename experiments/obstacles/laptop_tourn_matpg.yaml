# Laptop scale (10 to 16 minutes on two cores for two obstacles): MATPG with
# tournament selection, 150 roots, 40 generations, validation every 10.
base: base.yaml
name: laptop_tourn_matpg
generations: 40
graph: {algorithm: matpg, n_roots: 150}
selection: {method: tournament}
validation: {every: 10, episodes: 5}
