# Single-obstacle MAPLE training (tournament), 5 seeds per obstacle: the difficulty study
# (AUC) and the denominators of the normalised scores. Paper scale.
name: single_obstacle_maple
configs: [../obstacles/paper_tourn_maple.yaml]
obstacles: [[0], [1], [2], [3], [4]]
seeds: [0, 1, 2, 3, 4]
out: results/single_obstacle_maple
