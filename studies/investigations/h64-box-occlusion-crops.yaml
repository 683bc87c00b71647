# H64: in Box Closing the far view reaches the velocity through the global feature Theta_R, the mean of V
# over the points the camera sees (H61, H62), and neither pre-training's budget (H58), its pairs (H60) nor a
# contrastive term on Theta_R itself (H63) makes Theta_R hold across views. The heads then learn from one
# view only: every demonstration frame is seen whole from the demonstrations' camera. If the heads learn to
# ask less of Theta_R when part of the box goes unseen, they hold the far view better: train them on point
# draws of the demonstration frames that leave out the points beyond a random vertical plane, up to half
# the cloud (`policy.view_crop: 0.5`, with four cached draws per frame of which the first stays whole;
# the demonstrations, encoder and labels as shipped). Control: four draws without crops (H4 found draws
# alone changed nothing, on an older recipe). The shipped encoders (H58's, cached); study seed 0, seeds
# 0-2, ten episodes, paired:
#   equivbench compare results/h64-box-occlusion-crops results/h64-box-occlusion-crops --match equivact_draws4=equivact_crops
study: h64-box-occlusion-crops
title: "H64: Box Closing heads trained on demonstration clouds with parts left out"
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
  equivact_draws4:
    base: equivact
    label: "EquivAct, four point draws per frame"
    color: "#8c564b"
    params: {policy.cache_draws: 4}
  equivact_crops:
    base: equivact
    label: "EquivAct, four draws per frame, three with up to half the cloud cropped"
    color: "#17becf"
    params: {policy.cache_draws: 4, policy.view_crop: 0.5}
artefacts:
  - name: h64
    title: "H64: EquivAct on Box Closing, heads trained with and without cropped point draws"
    tasks: [box_close]
    methods: [equivact, equivact_draws4, equivact_crops]
    setups: [original, rot, scale, rot_scale]
