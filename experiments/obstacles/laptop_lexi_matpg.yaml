# Laptop scale (10 to 16 minutes on two cores for two obstacles): MATPG with
# lexicase selection, 150 roots, 40 generations, validation every 10.
base: base.yaml
name: laptop_lexi_matpg
generations: 40
graph: {algorithm: matpg, n_roots: 150}
selection: {method: lexicase}
validation: {every: 10, episodes: 5}
