# The first laptop-scale design of the two-obstacle study: the four configurations on Wall and Down with a
# third of the paper's population (500 MATPG / 333 MAPLE roots), the paper's episodes (3 of
# 1000 steps per task), 15 generations, validation at 0, 7 and 14, three seeds. Only scale
# parameters differ from the paper. Estimated on two cores at ~13,600 steps/s: lexicase MATPG
# ~40 min per seed, tournament MATPG ~20, lexicase MAPLE ~26, tournament MAPLE ~13: about
# 5 hours in all; resumable (checkpoint every generation).
name: third_two_obstacles
configs:
  - ../obstacles/third_lexi_matpg.yaml
  - ../obstacles/third_tourn_maple.yaml
  - ../obstacles/third_lexi_maple.yaml
  - ../obstacles/third_tourn_matpg.yaml
obstacles: [[0, 1]]
seeds: [0, 1, 2]
set: {generations: 15, checkpoint_every: 1, validation.every: 7}
out: results/third_two_obstacles
