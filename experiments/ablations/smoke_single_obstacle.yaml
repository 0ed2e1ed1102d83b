# The single-obstacle study at smoke scale (seconds per run): 12 MAPLE roots, 3 generations
# of 60-step episodes, each of the five obstacles, 2 seeds (make fig5 / fig6 SCALE=smoke).
name: smoke_single_obstacle
configs: [../obstacles/smoke_tourn_maple.yaml]
obstacles: [[0], [1], [2], [3], [4]]
seeds: [0, 1]
out: results/smoke_single_obstacle
