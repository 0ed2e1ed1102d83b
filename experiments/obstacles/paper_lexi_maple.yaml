# Paper scale: MAPLE with lexicase selection, 1000 roots, on the five obstacles.
base: base.yaml
name: paper_lexi_maple
graph: {algorithm: maple, n_roots: 1000}
selection: {method: lexicase}
