# H32: what does the quick pre-training give the frozen EquivAct at all? H31's control found that on Cloth
# Folding the encoder frozen at its random initialisation scores as the pre-trained one does (0.99 / 0.86 /
# 0.83 against 0.98 / 0.84 / 0.82 in Original / Scale / Rot+Scale): there the heads, with the end-effector
# channels, do the work. Object Covering is where pre-training seemed to carry the view (H23: training the
# encoder on with the heads lost its Rot and Scale). Here the same random frozen encoder (one pre-training
# step at learning rate 0, so that every other part of the cell is the shipped recipe's) beside the shipped
# EquivAct on Object Covering and Box Closing in the four setups, and Cloth Folding's Rot, which H31 did
# not run. Three seeds, ten episodes; seed 0's EquivAct cells are the quick study's.
#   equivbench compare results/h32-frozen-random-encoder results/h32-frozen-random-encoder --match equivact=equivact_frozen_random
study: h32-frozen-random-encoder
title: "H32: the pre-trained encoder against the same encoder frozen at its random initialisation"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
  tasks:
    box_close: {pretrain: 2000}
variants:
  equivact_frozen_random:
    base: equivact
    label: "EquivAct, encoder frozen at its random initialisation"
    color: "#7f7f7f"
    recipe_params: {pretrain.steps: 1, pretrain.lr: 0}
artefacts:
  - name: h32
    title: "H32: pre-trained and random frozen encoders"
    tasks: [object_cover, box_close]
    methods: [equivact, equivact_frozen_random]
    setups: [original, rot, scale, rot_scale]
  - name: h32_cloth_rot
    title: "H32: Cloth Folding under Rot"
    tasks: [cloth_fold]
    methods: [equivact, equivact_frozen_random]
    setups: [original, rot]
