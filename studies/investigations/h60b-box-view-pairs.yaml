# H60b: read right (H57), Box Closing's whole remaining gap is the view: with the camera turned with the
# scene the shipped EquivAct scores 1.00 under Rot and 0.96 under Rot+Scale, against 0.88 and 0.83 with the
# camera fixed (H59), and twice the pre-training steps do not close it (H58). The paper's pre-training pairs
# differ in instance and camera at once; H20's view pairs did nothing for Box Closing at 300 steps, measured
# before the flaps were read right. At the shipped budget (5,000 steps of 8 on 2,000 snapshots), do
# view pairs only (`pretrain.pairs: views`: one instance under two cameras) lift Rot and Rot+Scale? The shipped
# EquivAct, study seed 0, seeds 0-2, ten episodes; the control is H58's shipped rows (the same scenes):
#   equivbench compare results/h58-box-twice-the-steps-true-flaps results/h60b-box-view-pairs
study: h60b-box-view-pairs
title: "H60b: Box Closing pre-trained on view pairs"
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
tasks_config:
  box_close: {pretrain.pairs: views}
artefacts:
  - name: h60b
    title: "H60b: Box Closing pre-trained on view pairs"
    tasks: [box_close]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
