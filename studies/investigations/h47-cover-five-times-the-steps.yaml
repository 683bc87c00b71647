# H47: ten times the pre-training pairs (5,000 steps of 16, H43) lifted Object Covering's Rot and Rot+Scale
# to 0.87 at four times the quick profile's steps and twice its batch, 17-24 min a pre-training cell. Is it the
# steps or the pairs per step? The same 5,000 steps at the shipped batch of 8 (five times the shipped pairs,
# about half H43's cost, since a step's cost grows with its batch), on the same draw (study seed 0, seeds 0-2,
# ten episodes). The shipped EquivAct runs beside it on the same data and scenes (H35's cells), so the
# comparison is paired within one run; H43's numbers are the ten-times row:
#   equivbench compare results/h47-cover-five-times-the-steps results/h47-cover-five-times-the-steps --match equivact=equivact_steps5x
study: h47-cover-five-times-the-steps
title: "H47: Object Covering with five times the pre-training steps at the shipped batch"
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
  equivact_steps5x:
    base: equivact
    label: "EquivAct, 5,000 pre-training steps of 8 pairs"
    color: "#17becf"
    recipe_params: {pretrain.steps: 5000}
artefacts:
  - name: h47
    title: "H47: EquivAct on Object Covering, shipped and five times the pre-training steps"
    tasks: [object_cover]
    methods: [equivact, equivact_steps5x]
    setups: [original, rot, scale, rot_scale]
