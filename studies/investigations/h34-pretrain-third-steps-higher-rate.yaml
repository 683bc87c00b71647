# H34: H28 and H29's pre-training (the paper's 200 episodes for the cloth tasks, Box Closing's 2,000
# snapshots, 3,000 steps at 1e-3) lifted every task (twelve task-setups 0.86 against the shipped 0.70) but
# costs 7 min an encoder here. H33 found three times the rate worth about 3.3 times the steps in held-out
# accuracy on Cloth Folding at the quick budget. If that carries over, a third of H28/H29's steps at 3e-3
# reaches their accuracy and their policies at a third of the pre-training cost. Step 1 screens the
# held-out accuracy (`--stage pretrain`, after `--stage data`); the policies then run in every task and
# setup. Seeds 0-2, ten episodes. The control is the shipped `equivact` of H32 (Object Covering, Box
# Closing, Cloth Folding's Original and Rot) and H31 (Cloth Folding's Scale and Rot+Scale, twenty episodes),
# 40 pre-training episodes, so not in this study, whose data has 200; the same demonstrations and scenes:
#   equivbench compare results/h32-frozen-random-encoder results/h34-pretrain-third-steps-higher-rate --match equivact=equivact_pre1000_lr3e3
study: h34-pretrain-third-steps-higher-rate
title: "H34: the paper's pre-training data at a third of H28/H29's steps and three times the rate"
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
    cloth_fold: {pretrain: 200}
    object_cover: {pretrain: 200}
    box_close: {pretrain: 2000}
variants:
  equivact_pre1000_lr3e3:
    base: equivact
    label: "EquivAct, 1,000 pre-training steps at 3e-3 on 200 episodes"
    color: "#8c564b"
    recipe_params: {pretrain.steps: 1000, pretrain.lr: 0.003}
artefacts:
  - name: h34
    title: "H34: 1,000 pre-training steps at 3e-3 on the paper's data"
    tasks: [object_cover, box_close]
    methods: [equivact_pre1000_lr3e3]
    setups: [original, rot, scale, rot_scale]
  - name: h34_cloth
    title: "H34: Cloth Folding"
    tasks: [cloth_fold]
    methods: [equivact_pre1000_lr3e3]
    setups: [original, rot, scale, rot_scale]
