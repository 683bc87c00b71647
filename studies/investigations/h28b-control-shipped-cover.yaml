# H28's control: the shipped recipe (40 pre-training episodes, 300 steps, heads 64 / 32) on Object
# Covering with H28's seeds and demonstrations. Seed 0 is the quick study's own cells when both run on
# one results root.
study: h28b-control-shipped-cover
title: "H28 control: the shipped EquivAct on Object Covering, three seeds"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
artefacts:
  - name: h28b
    title: "H28 control: the shipped EquivAct"
    tasks: [object_cover]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
