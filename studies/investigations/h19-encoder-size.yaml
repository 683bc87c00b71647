# H19: the quick encoder is too small to be view-robust. H11-H17 gave it more pre-training (steps, data)
# and the Rot gap of Box Closing stayed; H18 found the normalisation frame is not the cause. The paper's
# encoder has H = C = 32 and 1024 points where the quick profile has 16 and 256: a partial view of 256
# points is sparse, so a change of view changes much of each kNN neighbourhood. Here: H = C = 32 and 512
# points (2 blocks, K = 8, 300 pre-training steps as in H10), on the fused VN edge layer to keep the cost
# down (the same function as the reference kernels, rounded differently). Same data and seeds as H10.
study: h19-encoder-size
title: "H19: a wider encoder on denser clouds"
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
  equivact_wide:
    base: equivact
    label: "EquivAct, H = C = 32, 512 points"
    color: "#393b79"
    recipe_params: {encoder.hidden: 32, encoder.out_channels: 32, encoder.points: 512, nn.kernels: fused}
    params: {encoder.hidden: 32, encoder.out_channels: 32, encoder.points: 512, nn.kernels: fused}
artefacts:
  - name: h19
    title: "H19: a wider encoder on denser clouds"
    tasks: [object_cover, box_close]
    methods: [equivact, equivact_wide]
    setups: [original, rot, rot_view]
