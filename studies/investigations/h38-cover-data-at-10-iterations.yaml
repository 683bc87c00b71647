# H38: does Object Covering lose Rot and Scale to data recorded on the cheaper cloth, or to a new draw?
# H35 trained the shipped EquivAct on data recorded at 5 cloth solver iterations (the cloth tasks 1.1.0)
# and scored Object Covering 0.95 / 0.61 / 0.73 / 0.48, against 0.98 / 0.76 / 0.92 / 0.56 for H34's
# policies (data at 10 iterations) evaluated at 5: the loss comes with the data, but the data at 5
# iterations are also another realisation of the same scenes. H13 found Object Covering's draws within
# 0.05 of each other, so a second draw (study seed 1) with data at 10 and at 5 iterations, both evaluated
# at 5, tells the cloth from the draw. This study records the data at 10 (`tasks_config`) and evaluates
# at 5 (the variant's `eval_tasks_config`); h38b-control-data-at-5-iterations.yaml is the same at 5.
#   equivbench compare results/h38b-control-data-at-5-iterations results/h38-cover-data-at-10-iterations --match equivact=equivact_data10
study: h38-cover-data-at-10-iterations
title: "H38: Object Covering, data recorded at 10 cloth solver iterations, evaluated at 5 (study seed 1)"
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
tasks_config:
  object_cover: {cloth.piterations: 10}
variants:
  equivact_data10:
    base: equivact
    label: "EquivAct, data at 10 cloth solver iterations"
    color: "#8c564b"
    eval_tasks_config:
      object_cover: {cloth.piterations: 5}
artefacts:
  - name: h38
    title: "H38: EquivAct on Object Covering, data at 10 iterations, evaluation at 5"
    tasks: [object_cover]
    methods: [equivact_data10]
    setups: [original, rot, scale, rot_scale]
