# H31's control: the shipped EquivAct (instance pairs) on Cloth Folding with H31's seeds, demonstrations
# and twenty evaluation episodes, and the same encoder frozen at its random initialisation (one
# pre-training step at learning rate 0: the recipe's own cell, so everything else is equal). If the
# random frozen encoder folds the long cloths and the pre-trained one does not, pre-training is what loses
# them; if both fail, it is the frozen features, whatever trained them.
study: h31b-control-cloth-proportions
title: "H31 control: instance pairs and a frozen random encoder on Cloth Folding"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 20
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
variants:
  equivact_frozen_random:
    base: equivact
    label: "EquivAct, encoder frozen at its random initialisation"
    color: "#7f7f7f"
    recipe_params: {pretrain.steps: 1, pretrain.lr: 0}
artefacts:
  - name: h31b
    title: "H31 control: instance pairs and a random frozen encoder"
    tasks: [cloth_fold]
    methods: [equivact, equivact_frozen_random]
    setups: [original, scale, rot_scale]
