# H68b: H68's check of claim (d) on three seeds fell short at p_Holm 0.056 (Rot+Scale -0.066 [-0.11, -0.03]),
# every estimate well inside the claim's 0.1, as H56's had. Three more training seeds (3-5) of the shipped
# `equivact` on the paper's 50 demonstrations, the four setups, the same scenes; seeds 0-2 are H68's cells
# (the same results root).
study: h68b-fifty-demos-six-seeds
title: "H68b: the shipped EquivAct recipe on 50 demonstrations, every task, six seeds"
profile: quick
backend: bullet
seeds: [0, 1, 2, 3, 4, 5]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 50
  pretrain: 200
  tasks:
    box_close: {pretrain: 2000}
artefacts:
  - name: h68b
    title: "H68b: the shipped EquivAct on 50 demonstrations, every task, six seeds"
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
