# H45's control: the shipped EquivAct on Box Closing on the same data and scenes (H34's cells, the quick
# reference's), so that the comparison is paired within this machine's run:
#   equivbench run studies/investigations/h45b-box-shipped-control.yaml
#   equivbench compare results/h45b-box-shipped-control results/h45-box-ten-times-the-pairs --match equivact=equivact_pairs10x
study: h45b-box-shipped-control
title: "H45 control: the shipped EquivAct on Box Closing, the same data and scenes"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 2000
artefacts:
  - name: h45
    title: "H45 control: the shipped EquivAct on Box Closing"
    tasks: [box_close]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
