# Table I of the paper, simulated: the real-robot protocol (position +-20 cm, orientation +-15 deg,
# 10 trials) as the `pos` setup, and the tabletop-to-mobile scale-up (objects 4-6x) as `large`.
# The paper's real-robot numbers stand beside ours under `large`, the closer proxy.
study: table1-real-protocol
title: "Table I (simulated proxy): EquivAct and PointNet+BC_aug under the real-robot protocol"
profile: quick
backend: bullet
episodes: 10
data:
  # the paper's real robots learned from 20 human demonstrations each (section VI)
  demos: {smoke: 2, quick: 20, paper: 20}
  pretrain: {smoke: 4, quick: 200, paper: 200}
  tasks:
    box_close: {pretrain: {smoke: 8, quick: 2000, paper: 20000}}
artefacts:
  - name: table1
    title: "Table I (simulated proxy)"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [pointnet_bc_aug, equivact]
    setups: [pos, large]
    paper:
      pointnet_bc_aug: {cloth_fold: {large: 0.083}, object_cover: {large: 0.0}, box_close: {large: 0.0}}
      equivact: {cloth_fold: {large: 0.919}, object_cover: {large: 0.825}, box_close: {large: 0.867}}
