# H50: H49 left open whether what 16 pairs a step buy on Cloth Folding (H46: Scale 0.89, Rot+Scale 0.95,
# against the shipped 5,000 steps of 8: 0.85, 0.77) is a less noisy gradient or the pairs seen in all. Twice
# the shipped steps at the shipped batch and rate (10,000 steps of 8: H46's pairs in all, at about H46's
# cost) separates them. Study seed 0, seeds 0-2, ten episodes, the shipped EquivAct beside it on the same
# data and scenes, paired within one run:
#   equivbench compare results/h50-cloth-twice-the-steps results/h50-cloth-twice-the-steps --match equivact=equivact_steps2x
study: h50-cloth-twice-the-steps
title: "H50: Cloth Folding with twice the shipped pre-training steps"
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
  equivact_steps2x:
    base: equivact
    label: "EquivAct, 10,000 pre-training steps of 8 pairs"
    color: "#17becf"
    recipe_params: {pretrain.steps: 10000, pretrain.batch: 8}
artefacts:
  - name: h50
    title: "H50: EquivAct on Cloth Folding, shipped and twice the pre-training steps"
    tasks: [cloth_fold]
    methods: [equivact, equivact_steps2x]
    setups: [original, rot, scale, rot_scale]
