# Paper scale: MATPG with tournament selection, 1500 roots, on the five obstacles.
base: base.yaml
name: paper_tourn_matpg
graph: {algorithm: matpg, n_roots: 1500}
selection: {method: tournament}
