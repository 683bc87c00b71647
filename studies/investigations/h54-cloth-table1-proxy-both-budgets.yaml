# H54: the quick reference regenerated with Cloth Folding's 2,500 pre-training steps of 16 pairs (H51) scored
# the Table I proxy's `large` (the cloth 4-6 times larger) 0.70, two of ten episodes ending in a cloth that blew
# up, where the 5,000 steps of 8 it replaced scored 0.91. One seed cannot tell a budget from a draw. Both
# budgets on three seeds under the real-robot protocol's two setups (`pos`, `large`), study seed 0, ten
# episodes, paired within one run:
#   equivbench compare results/h54-cloth-table1-proxy-both-budgets results/h54-cloth-table1-proxy-both-budgets --match equivact_8pairs=equivact
study: h54-cloth-table1-proxy-both-budgets
title: "H54: the Table I proxy on Cloth Folding at 2,500 steps of 16 pairs and at 5,000 of 8"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
variants:
  equivact_8pairs:
    base: equivact
    label: "EquivAct, 5,000 pre-training steps of 8 pairs (shipped before H51)"
    color: "#17becf"
    recipe_params: {pretrain.steps: 5000, pretrain.batch: 8}
artefacts:
  - name: h54
    title: "H54: EquivAct's Table I proxy on Cloth Folding at both pre-training budgets"
    tasks: [cloth_fold]
    methods: [equivact_8pairs, equivact]
    setups: [pos, large]
