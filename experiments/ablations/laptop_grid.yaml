# The paper's multi-obstacle ablation at laptop scale: 4 configurations x {2, 3, 4, 5}
# obstacles (easiest first: Wall, Down, then Maze, Jump, Stairs) x seeds [0, 1, 2].
name: laptop_grid
configs:
  - ../obstacles/laptop_tourn_maple.yaml
  - ../obstacles/laptop_tourn_matpg.yaml
  - ../obstacles/laptop_lexi_maple.yaml
  - ../obstacles/laptop_lexi_matpg.yaml
obstacles: [[0, 1], [0, 1, 4], [0, 1, 4, 2], [0, 1, 4, 2, 3]]
seeds: [0, 1, 2]
out: results/laptop_grid
