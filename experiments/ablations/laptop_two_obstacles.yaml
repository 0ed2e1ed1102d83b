# The four configurations of the paper on two obstacles (Wall, Down), laptop scale, one seed
# each: about an hour on two cores.
name: laptop_two_obstacles
configs:
  - ../obstacles/laptop_tourn_maple.yaml
  - ../obstacles/laptop_tourn_matpg.yaml
  - ../obstacles/laptop_lexi_maple.yaml
  - ../obstacles/laptop_lexi_matpg.yaml
obstacles: [[0, 1]]
seeds: [0]
out: results/laptop_two_obstacles
