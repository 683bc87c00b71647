# H51: on Cloth Folding every 8-pair budget measured lands Rot+Scale at 0.77-0.82 (H48-H50) and 5,000 steps of
# 16 pairs at 0.95 on every seed (H46). If the pairs per step are what counts, 2,500 steps of 16 (the shipped
# pairs in all, at about the shipped cost) keep most of H46's Rot+Scale. Study seed 0, seeds 0-2, ten
# episodes, the shipped EquivAct beside it on the same data and scenes, paired within one run:
#   equivbench compare results/h51-cloth-half-the-steps-twice-the-pairs results/h51-cloth-half-the-steps-twice-the-pairs --match equivact=equivact_batch16
study: h51-cloth-half-the-steps-twice-the-pairs
title: "H51: Cloth Folding with half the shipped pre-training steps at twice the pairs per step"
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
  equivact_batch16:
    base: equivact
    label: "EquivAct, 2,500 pre-training steps of 16 pairs"
    color: "#17becf"
    recipe_params: {pretrain.steps: 2500, pretrain.batch: 16}
artefacts:
  - name: h51
    title: "H51: EquivAct on Cloth Folding, shipped and 2,500 pre-training steps of 16 pairs"
    tasks: [cloth_fold]
    methods: [equivact, equivact_batch16]
    setups: [original, rot, scale, rot_scale]
