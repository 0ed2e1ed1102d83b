# The paper's population (1000 roots), lexicase without task labels: the roots train on the
# mixed task (each episode's sections drawn among the trained obstacles, as tournament) and
# each of the generation's episodes is a case (selection.cases: episodes). 2 episodes of
# 1000 steps per root per generation: the budget of lexicase's one episode on each of two
# tasks in the second laptop-scale design (onep_*).
base: base.yaml
name: onep_lexep_maple
graph: {algorithm: maple, n_roots: 1000}
selection: {method: lexicase, cases: episodes}
evaluation: {episodes: 2}
