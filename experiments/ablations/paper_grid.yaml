# The paper's multi-obstacle ablation at paper scale: 4 configurations x {2, 3, 4, 5}
# obstacles (easiest first: Wall, Down, then Maze, Jump, Stairs) x seeds [0, 1, 2, 3, 4, 5, 6, 7, 8, 9].
name: paper_grid
configs:
  - ../obstacles/paper_tourn_maple.yaml
  - ../obstacles/paper_tourn_matpg.yaml
  - ../obstacles/paper_lexi_maple.yaml
  - ../obstacles/paper_lexi_matpg.yaml
obstacles: [[0, 1], [0, 1, 4], [0, 1, 4, 2], [0, 1, 4, 2, 3]]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
out: results/paper_grid
