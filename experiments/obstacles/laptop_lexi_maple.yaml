# Laptop scale (about a quarter of an hour on two cores for two obstacles): MAPLE with
# lexicase selection, 100 roots, 60 generations, validation every 10.
base: base.yaml
name: laptop_lexi_maple
generations: 60
graph: {algorithm: maple, n_roots: 100}
selection: {method: lexicase}
validation: {every: 10, episodes: 5}
