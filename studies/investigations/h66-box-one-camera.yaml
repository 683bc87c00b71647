# H66's control: the shipped EquivAct (H58's cells), EquivAct w/o pre-training and PointNet+BC on Box
# Closing, demonstrations recorded by the scene's one camera as the paper's protocol has it. See
# h66-box-demo-views.yaml.
study: h66-box-one-camera
title: "H66 control: Box Closing on demonstrations recorded by one camera"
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
artefacts:
  - name: h66-control
    title: "H66 control: Box Closing, demonstrations from one camera"
    tasks: [box_close]
    methods: [equivact, equivact_no_pretrain, pointnet_bc]
    setups: [original, rot, scale, rot_scale]
