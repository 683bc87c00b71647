# H20: pre-training pairs that differ in the view alone. H10 showed the Rot gap of Object Covering and Box
# Closing is the change of viewpoint; H11-H19 (more pre-training, a steadier frame, a wider encoder) did
# not close it. Each pre-training pair differs in instance and camera at once, so the contrastive loss
# asks for instance invariance and view invariance together. Here every pair is one instance seen by
# two cameras (`pretrain.pairs: views`, PointContrast's multi-view pairs, which the paper sets aside
# for cross-instance pairs): if view robustness is what the pairs fail to teach, the Rot gap shrinks
# against H10 (same demonstrations, evaluation scenes, seeds and budget; compare with
# `equivbench compare results/h10-rot-view results/h20-view-pairs`). Scale and Rot+Scale are not
# evaluated: without cross-instance pairs nothing teaches non-uniform scale.
study: h20-view-pairs
title: "H20: pre-training pairs of one instance under two views"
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
tasks_config:
  object_cover: {pretrain.pairs: views}
  box_close: {pretrain.pairs: views}
artefacts:
  - name: h20
    title: "H20: pre-training pairs of one instance under two views"
    tasks: [object_cover, box_close]
    methods: [equivact]
    setups: [original, rot, rot_view]
