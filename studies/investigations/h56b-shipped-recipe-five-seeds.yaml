# H56b: H56's check of claim (d) on three seeds fell short at p_Holm 0.056 (Scale, Rot+Scale), every estimate
# well inside the claim's 0.1. Two more training seeds (3, 4) of the shipped `equivact`, the four setups, the
# same scenes; seeds 0-2 are H56's cells (the same results root).
study: h56b-shipped-recipe-five-seeds
title: "H56b: the shipped EquivAct recipe, every task, five seeds"
profile: quick
backend: bullet
seeds: [0, 1, 2, 3, 4]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
  tasks:
    box_close: {pretrain: 2000}
artefacts:
  - name: h56b
    title: "H56b: the shipped EquivAct, every task, five seeds"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
    claims:
      - id: "(d)"
        statement: "EquivAct holds in all setups (each less than 0.1 below its Original)"
        tests:
          - {change: equivact, setup: rot, above: -0.1}
          - {change: equivact, setup: scale, above: -0.1}
          - {change: equivact, setup: rot_scale, above: -0.1}
