# Where does the Rot gap come from? An exactly SIM(3)-equivariant policy in a scene that is turned about
# the vertical axis should score what it scores in Original, except for what is not turned with the
# scene: the camera. The `rot_view` setup turns the camera with the scene (its first cloud is the
# Original cloud turned, test `Setups.RotViewSeesTheOriginalSceneTurnedAndRotDoesNot`). If EquivAct
# scores Original's reward in rot_view, the whole Rot gap is the partial view (what pre-training is meant
# to make the encoder robust to); if not, something else breaks the symmetry.
study: h10-rot-view
title: "H10: Rot with the camera turned with the scene"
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
artefacts:
  - name: h10
    title: "H10: the Rot gap with and without the camera turned"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact]
    setups: [original, rot, rot_view]
