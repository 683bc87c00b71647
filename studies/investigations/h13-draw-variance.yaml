# How much of the quick result is the draw? H12's control found that in Cloth Folding EquivAct's
# three-seed mean is 0.72 on one draw of demonstrations and pre-training data (study seed 0) and 0.98 on
# another (study seed 1) at the same settings. If the same holds in Object Covering and Box Closing, the
# single-draw quick numbers misstate the method, and the Rot gap of H10 may be partly the draw. Same
# recipe, seeds and setups as H10 (study seed 0), on study seed 1.
study: h13-draw-variance
title: "H13: EquivAct on a second draw of data (study seed 1)"
profile: quick
backend: bullet
seed: 1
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
  - name: h13
    title: "H13: the quick recipe on study seed 1"
    tasks: [object_cover, box_close]
    methods: [equivact]
    setups: [original, rot, rot_view]
