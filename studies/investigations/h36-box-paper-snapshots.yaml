# H36: Box Closing's Rot and Rot+Scale are the view (H10, H30: with the camera turned with the scene the
# policies score their Original and Scale rewards), and the paper pre-trains for robustness to the view
# on 20,000 box snapshots where the quick profile records 2,000. Pre-training is step-bound (1,000 steps of
# 32 pairs at the quick profile), so ten times the snapshots costs only their recording (about 11 s per
# 2,000 here) and shows the encoder ten times as many cameras and flap poses in the same steps. The shipped
# EquivAct on Box Closing with the paper's 20,000 snapshots, seeds 0-2, ten episodes. The control is H34
# (2,000 snapshots; the same recipe as its variant, the same demonstrations and evaluation scenes):
#   equivbench compare results/h34-pretrain-third-steps-higher-rate results/h36-box-paper-snapshots --match equivact_pre1000_lr3e3=equivact
study: h36-box-paper-snapshots
title: "H36: the shipped EquivAct on Box Closing with the paper's 20,000 pre-training snapshots"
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
    box_close: {pretrain: 20000}
artefacts:
  - name: h36
    title: "H36: EquivAct on Box Closing, 20,000 pre-training snapshots"
    tasks: [box_close]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
