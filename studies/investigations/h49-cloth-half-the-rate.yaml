# H49: on Cloth Folding, 5,000 pre-training steps of 16 pairs (H46) close the proportions gap (Scale 0.89,
# Rot+Scale 0.95) and 5,000 of 8 (H48, shipped since 815fd7b) do not (0.85, 0.77). Is it the gradient's noise
# at 8 pairs, or the pairs seen in all? Half the rate at the shipped batch (1.5e-3 instead of 3e-3; the
# schedule's shape unchanged) lowers the step noise as a larger batch would, at the shipped cost. Study seed 0,
# seeds 0-2, ten episodes, the shipped EquivAct beside it on the same data and scenes, paired within one run:
#   equivbench compare results/h49-cloth-half-the-rate results/h49-cloth-half-the-rate --match equivact=equivact_half_rate
study: h49-cloth-half-the-rate
title: "H49: Cloth Folding with half the pre-training rate at the shipped budget"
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
  equivact_half_rate:
    base: equivact
    label: "EquivAct, pre-training at 1.5e-3"
    color: "#17becf"
    recipe_params: {pretrain.lr: 0.0015, pretrain.steps: 5000, pretrain.batch: 8}
artefacts:
  - name: h49
    title: "H49: EquivAct on Cloth Folding, shipped and at half the pre-training rate"
    tasks: [cloth_fold]
    methods: [equivact, equivact_half_rate]
    setups: [original, rot, scale, rot_scale]
