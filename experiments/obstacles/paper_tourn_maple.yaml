# Paper scale: MAPLE with tournament selection, 1000 roots, on the five obstacles.
base: base.yaml
name: paper_tourn_maple
graph: {algorithm: maple, n_roots: 1000}
selection: {method: tournament}
