# H59: H10 and H30 found Object Covering's and Box Closing's whole Rot and Rot+Scale gap to be the change of
# viewpoint (with the camera turned with the scene the policy scored its Original and Scale rewards), but their
# Box Closing figures were recorded before Bullet 1.3.0, when an open flap in a turned scene could count as
# closed (H57). Read right, is Box Closing's remaining gap (Rot 0.88, Rot+Scale 0.83 against 1.00 and 0.98 over
# three seeds) still the view? The shipped EquivAct's three seeds of H56/H58 (their trained policies, cached),
# evaluated in rot_view and rot_scale_view beside the four setups.
study: h59-box-turned-camera-true-flaps
title: "H59: Box Closing with the camera turned with the scene, flaps read right"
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
  - name: h59
    title: "H59: the shipped EquivAct on Box Closing, the camera fixed and turned with the scene"
    tasks: [box_close]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale, rot_view, rot_scale_view]
