# Hypothesis 8 of the fidelity investigation: demonstrations stop where the expert's sketch ends (about
# 36 / 39 / 78 steps) while evaluation runs to the horizon (50 / 50 / 100), so the last steps of every
# evaluation episode are states no demonstration shows; open loop, a policy trained on sketch-length
# demonstrations keeps its grippers closed and drifts there (`equivbench fit` on horizon-length demos).
# data.demo_length: horizon records what the expert does past its sketch (zero velocity, its last gripper
# value, exactly what the oracle does in evaluation) up to the horizon. Same recipes as H2 and H5.
study: h8-demo-length
title: "H8: demonstrations to the horizon"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
  demo_length: horizon
  tasks:
    box_close: {pretrain: 2000}
# Run at 1,000 policy steps, the quick profile of the time (it is 3,000 since H9): pinned here so that
# a rerun gives the numbers recorded in results/reference/investigations/README.md.
variants:
  equivact_text_1k:
    base: equivact_text
    label: "EquivAct (paper's text)"
    params: {policy.steps: 1000}
  equivact_lf_eef_global:
    base: equivact_text
    label: "EquivAct, local-feature decoder + eef and global channels"
    color: "#7f7f7f"
    recipe_params: {decoder.local_features: true}
    params: {head.velocity_input: local_eef, head.velocity_global: true, policy.steps: 1000}
artefacts:
  - name: h8
    title: "H8: demonstrations recorded to the horizon"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact_text_1k, equivact_lf_eef_global]
    setups: [original, rot, scale, rot_scale]
