# Laptop scale (about a quarter of an hour on two cores for two obstacles): MATPG with
# tournament selection, 150 roots, 60 generations, validation every 10.
base: base.yaml
name: laptop_tourn_matpg
generations: 60
graph: {algorithm: matpg, n_roots: 150}
selection: {method: tournament}
validation: {every: 10, episodes: 5}
