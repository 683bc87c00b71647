# H52: H51's 2,500 pre-training steps of 16 pairs (the shipped cost) lift Cloth Folding to 1.00 / 1.00 / 0.98 /
# 0.90. Do they keep what the shipped 5,000 steps of 8 give Object Covering and Box Closing (H47, H48), where the
# steps rather than the pairs per step carried the gain? The variant only, study seed 0, seeds 0-2, ten episodes;
# the shipped rows are H47's and H48's on the same data, seeds and scenes (add `equivact` to `methods` to run
# them beside it, four more pre-training cells).
study: h52-cover-box-half-the-steps-twice-the-pairs
title: "H52: Object Covering and Box Closing with half the shipped pre-training steps at twice the pairs per step"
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
variants:
  equivact_batch16:
    base: equivact
    label: "EquivAct, 2,500 pre-training steps of 16 pairs"
    color: "#17becf"
    recipe_params: {pretrain.steps: 2500, pretrain.batch: 16}
artefacts:
  - name: h52
    title: "H52: EquivAct on Object Covering and Box Closing, 2,500 pre-training steps of 16 pairs"
    tasks: [object_cover, box_close]
    methods: [equivact_batch16]
    setups: [original, rot, scale, rot_scale]
