# The single-obstacle study at laptop scale: MAPLE with tournament selection, 100 roots,
# 40 generations (validation every 10), each of the five obstacles, 3 seeds: 15 runs
# (make fig5 / fig6 SCALE=laptop).
name: laptop_single_obstacle
configs: [../obstacles/laptop_tourn_maple.yaml]
obstacles: [[0], [1], [2], [3], [4]]
seeds: [0, 1, 2]
out: results/laptop_single_obstacle
