# The paper's single-obstacle study: MAPLE with tournament selection, 1000 roots, 2000
# generations, 5 seeds per obstacle. Its validation curves give the difficulty AUC (Fig. 5)
# and the denominators D of every normalised score; its champions, re-tested on every
# obstacle, Fig. 6 (make fig5 / fig6 SCALE=paper).
name: paper_single_obstacle
configs: [../obstacles/paper_tourn_maple.yaml]
obstacles: [[0], [1], [2], [3], [4]]
seeds: [0, 1, 2, 3, 4]
out: results/paper_single_obstacle
