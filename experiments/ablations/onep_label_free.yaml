# Lexicase without task labels (the paper's future work): MATPG and MAPLE with
# selection.cases: episodes on Wall and Down, in the second laptop-scale design (the paper's
# population, 11 generations, validation at 0 and 10 with 5 episodes per case, seeds 0-2),
# written beside the four configurations of results/onep_two_obstacles so that
# `matpg stats results/onep_two_obstacles` compares all six (the same episode budget per
# generation as lexicase's two tasks). Resumable (checkpoint every generation).
name: onep_label_free
configs:
  - ../obstacles/onep_lexep_matpg.yaml
  - ../obstacles/onep_lexep_maple.yaml
obstacles: [[0, 1]]
seeds: [0, 1, 2]
set: {generations: 11, checkpoint_every: 1, validation.every: 10}
out: results/onep_two_obstacles
