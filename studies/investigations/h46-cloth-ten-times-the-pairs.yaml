# H46: ten times the pre-training pairs (5,000 steps of 16 pairs, H43's budget) closed most of Object
# Covering's Rot gap (H43) and raised Box Closing's Rot and Rot+Scale (H45). Cloth Folding's gap is another
# one: the shipped recipe holds Rot (0.98) and falls under Scale and Rot+Scale (0.77 / 0.65 over three
# seeds, H35), where the cloth's proportions change. Does the same budget lift them? Seeds 0-2, ten
# episodes; the shipped EquivAct runs beside it on the same data and scenes (H35's cells, the quick
# reference's for seed 0), so the comparison is paired within one run:
#   equivbench compare results/h46-cloth-ten-times-the-pairs results/h46-cloth-ten-times-the-pairs --match equivact=equivact_pairs10x
study: h46-cloth-ten-times-the-pairs
title: "H46: Cloth Folding with ten times the pre-training pairs"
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
  equivact_pairs10x:
    base: equivact
    label: "EquivAct, 5,000 pre-training steps of 16 pairs"
    color: "#8c564b"
    recipe_params: {pretrain.steps: 5000, pretrain.batch: 16}
artefacts:
  - name: h46
    title: "H46: EquivAct on Cloth Folding, shipped and ten times the pre-training pairs"
    tasks: [cloth_fold]
    methods: [equivact, equivact_pairs10x]
    setups: [original, rot, scale, rot_scale]
