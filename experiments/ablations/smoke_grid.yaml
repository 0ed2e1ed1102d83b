# The paper's multi-obstacle ablation at smoke scale: 4 configurations x {2, 3, 4, 5}
# obstacles (easiest first: Wall, Down, then Maze, Jump, Stairs) x seeds [0, 1].
name: smoke_grid
configs:
  - ../obstacles/smoke_tourn_maple.yaml
  - ../obstacles/smoke_tourn_matpg.yaml
  - ../obstacles/smoke_lexi_maple.yaml
  - ../obstacles/smoke_lexi_matpg.yaml
obstacles: [[0, 1], [0, 1, 4], [0, 1, 4, 2], [0, 1, 4, 2, 3]]
seeds: [0, 1]
out: results/smoke_grid
