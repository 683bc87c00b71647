# H18: the partial view moves the cloud's normalisation frame. Two views of one Box Closing state (the
# first frames of `rot` and `rot_view` demonstrations of the same evaluation scene) have centroids
# 0.18-0.57 mean radii apart. Everything downstream of the encoder's centring moves with it: the
# per-point features (the edge layer reads x~_i), and, in the shipped heads, the channel y~ = (y - Theta_c)
# / Theta_s, the end-effector's position in that frame, which pre-training cannot make robust because it
# is not an encoder feature. Two fixes, each against H10's shipped recipe (same data, seeds, encoders
# where shared):
#   (a) heads without y~ (`head.eef_position: false`): the velocity branch keeps the offsets y~ - x~_n,
#       which do not depend on the centroid; same encoders as H10;
#   (b) EFEM-style centroid noise in pre-training (`encoder.center_noise_std: 0.2` radii per axis, about
#       the measured shift), so the encoder learns features that do not depend on where the centroid falls.
study: h18-view-frame
title: "H18: the view moves the normalisation frame"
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
    box_close: {pretrain: 2000}
variants:
  equivact_no_eef_pos:
    base: equivact
    label: "EquivAct, heads without y~"
    color: "#8c564b"
    params: {head.eef_position: false}
  equivact_center_noise:
    base: equivact
    label: "EquivAct, centroid noise 0.2 in pre-training"
    color: "#17becf"
    recipe_params: {encoder.center_noise_std: 0.2}
artefacts:
  - name: h18
    title: "H18: the view moves the normalisation frame"
    tasks: [object_cover, box_close]
    methods: [equivact, equivact_no_eef_pos, equivact_center_noise]
    setups: [original, rot, rot_view]
