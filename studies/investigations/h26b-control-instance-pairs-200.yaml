# H26b: the control of H26 (h26-mixed-pairs-200.yaml): the shipped instance pairs on the same 200
# pre-training episodes, the same demonstrations, seeds, budget and setups.
study: h26b-control-instance-pairs-200
title: "H26b: the paper's instance pairs on 200 pre-training episodes (control of H26)"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
artefacts:
  - name: h26b
    title: "H26b: instance pairs on 200 pre-training episodes"
    tasks: [object_cover]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
