# The second laptop-scale design: the four configurations on Wall and Down with the
# paper's population (1500 MATPG / 1000 MAPLE roots) and 1 episode of 1000 steps per task
# (tournament: 1 mixed episode, whose sections are drawn among Wall and Down), 11
# generations, validation at 0 and 10 (5 episodes per case, as the paper), three seeds.
# Only scale parameters differ from the paper. The first design (third_two_obstacles: a
# third of the population, 3 episodes, 15 generations) learned only from generation 10 on:
# its best random start was far weaker (77 on Wall against 130 for 1500 roots). Per
# generation this one costs about what the first one did; resumable (checkpoint every
# generation).
name: onep_two_obstacles
configs:
  - ../obstacles/onep_lexi_matpg.yaml
  - ../obstacles/onep_tourn_maple.yaml
  - ../obstacles/onep_lexi_maple.yaml
  - ../obstacles/onep_tourn_matpg.yaml
obstacles: [[0, 1]]
seeds: [0, 1, 2]
set: {generations: 11, checkpoint_every: 1, validation.every: 10}
out: results/onep_two_obstacles
