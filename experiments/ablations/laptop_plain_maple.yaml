# MAPLE on plain HalfCheetah-v5 at laptop scale (200 roots, 30 generations), 3 seeds: the
# agents of Fig. 3 (body sizes) and the "None" training column of Fig. 6
# (make fig3 / fig6 SCALE=laptop).
name: laptop_plain_maple
configs: [../laptop.yaml]
seeds: [0, 1, 2]
out: results/laptop_plain_maple
