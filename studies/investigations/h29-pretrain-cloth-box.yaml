# H29: does H28's pre-training carry over to the other two tasks? H28 (Object Covering: the paper's 200
# pre-training episodes at 3,000 steps, heads 64 / 32) brought Rot from 0.46 to 0.89 and Scale from 0.69
# to 0.93 beyond noise. Here the same 3,000 steps on Cloth Folding (200 episodes, the paper's count)
# and Box Closing (its shipped 2,000 episodes, so only the steps change). Pre-training runs on the fused
# kernels (1.6x per quick step, BM_PretrainStep), as a quick profile that affords this budget would; the
# control is h29b-control-shipped-cloth-box.yaml (the shipped recipe on the same seeds).
study: h29-pretrain-cloth-box
title: "H29: 3,000 pre-training steps on Cloth Folding (200 episodes) and Box Closing (2,000 episodes)"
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
    cloth_fold: {pretrain: 200}
    box_close: {pretrain: 2000}
variants:
  equivact_pre3000f:
    base: equivact
    label: "EquivAct, 3,000 pre-training steps on the fused kernels"
    color: "#843c39"
    recipe_params: {pretrain.steps: 3000, nn.kernels: fused}
artefacts:
  - name: h29
    title: "H29: 3,000 pre-training steps (fused kernels), heads 64 / 32"
    tasks: [cloth_fold, box_close]
    methods: [equivact_pre3000f]
    setups: [original, rot, scale, rot_scale]
