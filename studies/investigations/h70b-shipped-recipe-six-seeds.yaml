# H70b: H68b after H70, that is the shipped `equivact` with Cloth Folding's quick pre-training at 5,000
# steps of 16 pairs: the three tasks, the four setups, seeds 0-5, claims (d) checked on the six seeds.
# Object Covering's and Box Closing's cells are H68b's, Cloth Folding's encoders and heads H70's (run with
# --results pointing at their results root).
study: h70b-shipped-recipe-six-seeds
title: "H70b: the shipped EquivAct recipe after H70, every task, six seeds"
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
  - name: h70b
    title: "H70b: the shipped EquivAct (Cloth Folding pre-trained 5,000 steps of 16) on 50 demonstrations, six seeds"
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
