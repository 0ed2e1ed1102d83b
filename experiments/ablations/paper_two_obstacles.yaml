# The paper-scale check: the four configurations at the paper's scale (1000 MAPLE roots, 1500
# MATPG roots, 3 episodes of 1000 steps per task) on Wall and Down, 51 generations so that
# validation runs at 0 and 50 as the original's first two points. One seed. Lexicase MATPG
# and tournament MAPLE first (the two the issue asks for at least); about 3 hours each for
# lexicase MATPG on two cores, so a run spans sessions: resume with the same command.
name: paper_two_obstacles
configs:
  - ../obstacles/paper_lexi_matpg.yaml
  - ../obstacles/paper_tourn_maple.yaml
  - ../obstacles/paper_lexi_maple.yaml
  - ../obstacles/paper_tourn_matpg.yaml
obstacles: [[0, 1]]
seeds: [0]
set: {generations: 51, checkpoint_every: 1}
out: results/paper_two_obstacles
