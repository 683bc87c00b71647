# H68: H56 on the paper's 50 demonstrations per task (section V: "50 noisy demonstrations") instead of
# the quick profile's 20. On Box Closing (H67) they lifted the turned scenes beyond 90 degrees of yaw
# from 0.78 / 0.77 to 0.90 / 0.90 (Rot / Rot+Scale) and met the issue's bar to the rounding. Before the quick
# profile records 50, the same check on every task: the shipped `equivact`, study seed 0, seeds 0-2, ten
# episodes, the four setups and the Table I proxy's two; claims (a) and (d) checked on three seeds. Box
# Closing's four setups are H67's cells (the same results root). The control is H56:
#   equivbench compare results/h56-shipped-recipe-three-seeds results/h68-fifty-demos-three-seeds
study: h68-fifty-demos-three-seeds
title: "H68: the shipped EquivAct recipe on the paper's 50 demonstrations, every task, three seeds"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 50
  pretrain: 200
  tasks:
    box_close: {pretrain: 2000}
artefacts:
  - name: h68
    title: "H68: the shipped EquivAct on 50 demonstrations, every task, three seeds"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
    # Claim (d) of Fig. 5 (studies/fig5-baselines.yaml), and EquivAct's part of (a), over three seeds.
    claims:
      - id: "(a)"
        statement: "EquivAct does well in Original (mean over tasks above 0.6)"
        tests:
          - {mean: equivact, setup: original, above: 0.6}
      - id: "(d)"
        statement: "EquivAct holds in all setups (each less than 0.1 below its Original)"
        tests:
          - {change: equivact, setup: rot, above: -0.1}
          - {change: equivact, setup: scale, above: -0.1}
          - {change: equivact, setup: rot_scale, above: -0.1}
  - name: h68-table1
    title: "H68: the Table I proxy on 50 demonstrations, three seeds"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact]
    setups: [pos, large]
