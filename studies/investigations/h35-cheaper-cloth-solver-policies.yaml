# H35: the cloth tasks 1.1.0 run Bullet's cloth solver at 5 iterations instead of 10 (the experts keep
# 0.97-1.00 in every setup, docs/performance.md). Does the cheaper cloth change what the shipped recipe's
# policies score? The shipped EquivAct (H34's budget: 1,000 pre-training steps at 3e-3 on 200 episodes) on
# Cloth Folding and Object Covering, seeds 0-2, ten episodes; seed 0's cells are the quick study's. The
# control is H34 at 10 iterations (the same recipe as its variant, the same evaluation scenes; the data were
# recorded on the other cloth). Box Closing has no cloth: its cells keep their keys and H34's numbers.
# The second control, H34's trained policies evaluated on the new cloth, ran each of H34's evaluation cells
# through `equivbench exec-cell` with the task version and cloth.piterations edited in its cell.json
# (results/reference/investigations/README.md, H35).
#   equivbench compare results/h34-pretrain-third-steps-higher-rate results/h35-cheaper-cloth-solver-policies --match equivact_pre1000_lr3e3=equivact
study: h35-cheaper-cloth-solver-policies
title: "H35: the shipped EquivAct on the cloth tasks with 5 cloth solver iterations"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
artefacts:
  - name: h35
    title: "H35: EquivAct, 5 cloth solver iterations"
    tasks: [cloth_fold, object_cover]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
