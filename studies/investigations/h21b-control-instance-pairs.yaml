# H21b: the control of H21, the shipped instance pairs in the same four setups at the same seeds. Its
# Original and Rot cells are H10's (the same keys, taken from the cache); Scale and Rot+Scale are new.
study: h21b-control-instance-pairs
title: "H21b: the shipped instance pairs in the four paper setups (control of H21)"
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
  - name: h21b
    title: "H21b: the shipped instance pairs in the four paper setups"
    tasks: [object_cover, box_close]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
