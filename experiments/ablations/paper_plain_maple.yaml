# MAPLE on plain HalfCheetah-v5 at the MAPLE paper's settings (1000 roots, 2000
# generations), 5 seeds as the paper's Fig. 3: its agents, and the "None" training column
# of Fig. 6 (make fig3 / fig6 SCALE=paper).
name: paper_plain_maple
configs: [../maple_half_cheetah.yaml]
seeds: [0, 1, 2, 3, 4]
out: results/paper_plain_maple
