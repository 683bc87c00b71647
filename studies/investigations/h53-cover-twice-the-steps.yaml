# H53: Object Covering is the one task short of the bar at the shipped budget (5,000 steps of 8: 0.99 / 0.86 /
# 0.99 / 0.81, H47): its policies fail the scenes turned far from the demonstrations' view. On Object Covering
# the steps, not the pairs per step, carried the gain so far (1,000 -> 5,000 steps of 8: Rot +0.25, Rot+Scale
# +0.34; 5,000 of 16 no better than 5,000 of 8, H43). If the far view is still a matter of steps, twice them
# (10,000 of 8, at twice the cost) lift Rot and Rot+Scale towards Original. Study seed 0, seeds 0-2, ten
# episodes, the shipped EquivAct beside it on the same data and scenes, paired within one run:
#   equivbench compare results/h53-cover-twice-the-steps results/h53-cover-twice-the-steps --match equivact=equivact_steps2x
study: h53-cover-twice-the-steps
title: "H53: Object Covering with twice the shipped pre-training steps"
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
  - name: h53
    title: "H53: EquivAct on Object Covering, shipped and twice the pre-training steps"
    tasks: [object_cover]
    methods: [equivact, equivact_steps2x]
    setups: [original, rot, scale, rot_scale]
