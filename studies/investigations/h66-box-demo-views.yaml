# H66: Box Closing's far view. The shipped EquivAct misses a flap, mostly the lid, in scenes turned
# 184-313 degrees (H57, H61), where the fixed camera sees the open lid in front of the box or beside it;
# turned with the camera those scenes are solved (H59), and no change of pre-training or of the heads'
# inputs held them (H58, H60-H65). The heads have only ever seen the demonstrations' one view. If the gap
# is the views the heads were trained on, the same demonstrations recorded by four cameras (the scene's and
# three turned 90, 180 and 270 degrees about the vertical through its target: data.demo_views, four times the
# clouds, the same states and actions) lift Rot and Rot+Scale to within 0.1 of Original. This is not the
# paper's protocol (one camera records the demonstrations); it measures what a second camera would buy.
# Beside it, on the same two kinds of data: EquivAct w/o pre-training (do the views do pre-training's work
# of carrying the policy across views?) and PointNet+BC (a baseline without equivariance: a turned scene
# asks it for turned actions, which views of the demonstrated scene do not show). The control is the same study on one camera (h66-box-one-camera.yaml; its EquivAct cells are H58's):
#   equivbench compare results/h66-box-one-camera results/h66-box-demo-views
study: h66-box-demo-views
title: "H66: Box Closing on demonstrations recorded by four cameras"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  demo_views: 4
  pretrain: 200
  tasks:
    box_close: {pretrain: 2000}
artefacts:
  - name: h66
    title: "H66: Box Closing, demonstrations from four cameras"
    tasks: [box_close]
    methods: [equivact, equivact_no_pretrain, pointnet_bc]
    setups: [original, rot, scale, rot_scale]
