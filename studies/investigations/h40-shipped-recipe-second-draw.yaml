# H40: H38 found Object Covering's draws of data far apart at the shipped recipe (Rot 0.61 on study seed 0,
# 0.87 on study seed 1). How do the other two tasks fare on the second draw? The shipped EquivAct on
# Cloth Folding and Box Closing at study seed 1 (other demonstrations, pre-training data and evaluation
# scenes outside Original), seeds 0-2, ten episodes; Object Covering on this draw is H38's control
# (h38b-control-data-at-5-iterations.yaml). Study seed 0's numbers are H35 (Cloth Folding) and H34 (Box
# Closing); the scenes differ, so the two draws are compared as independent samples, not paired.
study: h40-shipped-recipe-second-draw
title: "H40: the shipped EquivAct on a second draw of data (study seed 1), Cloth Folding and Box Closing"
profile: quick
backend: bullet
seed: 1
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
  tasks:
    box_close: {pretrain: 2000}
artefacts:
  - name: h40
    title: "H40: EquivAct on study seed 1"
    tasks: [cloth_fold, box_close]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
