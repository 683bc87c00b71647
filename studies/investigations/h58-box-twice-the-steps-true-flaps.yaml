# H58: Box Closing's Rot and Rot+Scale rewards were inflated until Bullet 1.3.0 (an open flap in a turned
# scene read 2 pi and counted as closed; H57). Rescored, the shipped EquivAct's Box Closing over three seeds
# is 1.00 / 0.88 / 0.98 / 0.83: what it misses is one flap, mostly the lid, in scenes turned 170-315 degrees
# from the demonstrations' view, the far view that twice the pre-training steps closed in Object Covering
# (H53, H55). If Box Closing's far view is pre-training budget too, 10,000 steps of 8 pairs (Object Covering's
# budget) lift its Rot and Rot+Scale to within 0.1 of Original. Both budgets, study seed 0, seeds 0-2, ten
# episodes, paired:
#   equivbench compare results/h58-box-twice-the-steps-true-flaps results/h58-box-twice-the-steps-true-flaps --match equivact=equivact_box_steps2x
study: h58-box-twice-the-steps-true-flaps
title: "H58: Box Closing at twice the pre-training steps, flaps read right"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
  tasks:
    box_close: {pretrain: 2000}
variants:
  equivact_box_steps2x:
    base: equivact
    label: "EquivAct, 10,000 pre-training steps of 8 pairs"
    color: "#17becf"
    recipe_params: {pretrain.steps: 10000, pretrain.batch: 8}
artefacts:
  - name: h58
    title: "H58: EquivAct on Box Closing, 5,000 (shipped) and 10,000 pre-training steps"
    tasks: [box_close]
    methods: [equivact, equivact_box_steps2x]
    setups: [original, rot, scale, rot_scale]
