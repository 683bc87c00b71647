# H21: half the pre-training pairs of one instance under two views, half of two instances. H20's view
# pairs raised Object Covering's Rot from 0.49 to 0.72 (paired +0.23 [+0.07, +0.41]) but teach nothing
# about non-uniform scale, which the paper's cross-instance pairs are for. `pretrain.pairs: mixed` makes
# the even groups view pairs and the odd ones instance pairs: if both signals can be had at once, Rot
# keeps H20's gain and Scale and Rot+Scale hold against the instance pairs of the shipped recipe (the
# control is h21b-control-instance-pairs.yaml: the same study with the default pairs; its Original and
# Rot cells are H10's). Same demonstrations, evaluation scenes, seeds and budget as H10.
study: h21-mixed-pairs
title: "H21: view pairs and instance pairs, half and half"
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
  object_cover: {pretrain.pairs: mixed}
  box_close: {pretrain.pairs: mixed}
artefacts:
  - name: h21
    title: "H21: view pairs and instance pairs, half and half"
    tasks: [object_cover, box_close]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
