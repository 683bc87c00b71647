# H16: Box Closing rises with the pre-training budget (Original 0.63 -> 0.74 -> 0.79, Rot 0.47 -> 0.49 ->
# 0.60 at 300, 1,500 and 3,000 steps). Does the trend go on at 6,000 steps? The fused VN edge layer
# (nn.kernels: fused, issue 13) makes a step 2-3x faster, so this costs about what H16 did. Its rounding
# differs from the reference kernels, so its training run is a different draw of the same computation,
# not a bit-for-bit continuation. Same data and seeds as H10, H11 and H16.
study: h17-box-pretrain-6000
title: "H17: Box Closing with 6,000 pre-training steps (fused kernels)"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
  tasks:
    box_close: {pretrain: 2000}
variants:
  equivact_pre6000_fused:
    base: equivact
    label: "EquivAct, 6,000 pre-training steps (fused)"
    color: "#843c39"
    recipe_params: {pretrain.steps: 6000, nn.kernels: fused}
    params: {nn.kernels: fused}
artefacts:
  - name: h17
    title: "H17: Box Closing, 6,000 pre-training steps"
    tasks: [box_close]
    methods: [equivact_pre6000_fused]
    setups: [original, rot]
