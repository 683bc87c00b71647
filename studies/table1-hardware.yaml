# Table I of the paper on a robot: the real-robot protocol (position +-20 cm, orientation +-15 deg,
# 10 trials; objects 4-6x larger than in the demonstrations' scenes) through the remote backend.
# As shipped it drives the reference robot (`serve: bullet`: every cell starts its own
# `equivbench robot-server` over Bullet and stops it afterwards), so it runs anywhere and equals
# table1-real-protocol.yaml episode for episode. For a lab's robot replace backend_config with
# {endpoint: "tcp://HOST:PORT"} (docs/hardware.md). Pre-training data always comes from simulation,
# as in the paper.
study: table1-hardware
title: "Table I on a robot (here the reference robot): EquivAct and PointNet+BC_aug under the real-robot protocol"
profile: quick
backend: remote
backend_config: {serve: bullet}
episodes: 10
data:
  # the paper's real robots learned from 20 human demonstrations each (section VI)
  demos: {smoke: 2, quick: 20, paper: 20}
  pretrain: {smoke: 4, quick: 200, paper: 200}
  pretrain_backend: bullet
  tasks:
    box_close: {pretrain: {smoke: 8, quick: 2000, paper: 20000}}
artefacts:
  - name: table1
    title: "Table I (robot protocol)"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [pointnet_bc_aug, equivact]
    setups: [pos, large]
    paper:
      pointnet_bc_aug: {cloth_fold: {large: 0.083}, object_cover: {large: 0.0}, box_close: {large: 0.0}}
      equivact: {cloth_fold: {large: 0.919}, object_cover: {large: 0.825}, box_close: {large: 0.867}}
