# H56: the issue's bar is a three-seed mean per task and setup (0.8 or more, within 0.1 of Original). Since
# H55 every task has the budget measured best for it, but the three-seed figures came from different studies
# and, for Cloth Folding and Box Closing, from Bullet 1.1.0, before a held node was kept on the floor. The
# shipped `equivact` itself, every task and setup, study seed 0, seeds 0-2, ten episodes, on today's backend
# (seed 0 is the quick reference's cells), and the Table I proxy's two setups beside them. The report checks
# claim (d) of Fig. 5 on the three seeds, which the one-seed quick reference cannot show beyond noise.
study: h56-shipped-recipe-three-seeds
title: "H56: the shipped EquivAct recipe, every task, three seeds"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
  tasks:
    box_close: {pretrain: 2000}
artefacts:
  - name: h56
    title: "H56: the shipped EquivAct, every task, three seeds"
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
  - name: h56-table1
    title: "H56: the Table I proxy, three seeds"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact]
    setups: [pos, large]
