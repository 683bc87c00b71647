# H10 found that the Rot gap of Object Covering and Box Closing is the partial view: with the camera
# turned with the scene EquivAct scores its Original reward. Robustness to the view is what the paper's
# pre-training is for (random camera yaw per sample), and the quick profile pre-trains 300 steps of 8
# pairs against the paper's 20,000 of 16. With decoder.local_features the contrastive loss trains the
# per-point features the heads read, so more pre-training should now make them more view-robust.
# The shipped recipe with 1,500 pre-training steps; compare with equivact in H10 (same data and seeds).
study: h11-pretrain-steps
title: "H11: five times more pre-training for view robustness"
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
  equivact_pre1500:
    base: equivact
    label: "EquivAct, 1,500 pre-training steps"
    color: "#843c39"
    recipe_params: {pretrain.steps: 1500}
artefacts:
  - name: h11
    title: "H11: 1,500 pre-training steps"
    tasks: [object_cover, box_close]
    methods: [equivact_pre1500]
    setups: [original, rot, rot_view]
