# Paper scale: MATPG with lexicase selection, 1500 roots, on the five obstacles.
base: base.yaml
name: paper_lexi_matpg
graph: {algorithm: matpg, n_roots: 1500}
selection: {method: lexicase}
