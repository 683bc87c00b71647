# H38's control: the shipped EquivAct on Object Covering at study seed 1, data recorded and policies
# evaluated at the shipped 5 cloth solver iterations (the same scenes and seeds as H38).
study: h38b-control-data-at-5-iterations
title: "H38 control: Object Covering, data and evaluation at 5 cloth solver iterations (study seed 1)"
profile: quick
backend: bullet
seed: 1
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
artefacts:
  - name: h38b
    title: "H38 control: EquivAct on Object Covering, data and evaluation at 5 iterations"
    tasks: [object_cover]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
