# MAPLE on plain HalfCheetah-v5 at smoke scale, 2 seeds: the agents of Fig. 3 (body sizes)
# and the "None" training column of Fig. 6 (make fig3 / fig6 SCALE=smoke).
name: smoke_plain_maple
configs: [../smoke.yaml]
seeds: [0, 1]
out: results/smoke_plain_maple
