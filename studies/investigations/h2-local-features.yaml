# Hypothesis 2 of the fidelity investigation (results/reference/investigations/README.md): the decoder
# reads only Theta_R (the mean of the per-point features V), Theta_inv and the query, so PointInfoNCE
# never trains the per-point features the velocity head reads. decoder.local_features feeds the decoder
# the invariants of V at the observed point nearest each query (<V_c, Theta_R,c> and <V_c, q>), which
# trains V directly. Frozen encoder, with the paper's read-out and with the end-effector and global
# channels of H1; three training seeds. equivact_text and equivact_eef_global repeat H1's cells.
study: h2-local-features
title: "H2: pre-training the per-point features"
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
# Run at 1,000 policy steps, the quick profile of the time (it is 3,000 since H9): pinned here so that
# a rerun gives the numbers recorded in results/reference/investigations/README.md.
variants:
  equivact_text_1k:
    base: equivact_text
    label: "EquivAct (paper's text)"
    params: {policy.steps: 1000}
  equivact_eef_global:
    base: equivact_text
    label: "EquivAct + eef and global channels"
    color: "#17becf"
    params: {head.velocity_input: local_eef, head.velocity_global: true, policy.steps: 1000}
  equivact_lf:
    base: equivact_text
    label: "EquivAct, local-feature decoder"
    color: "#bcbd22"
    recipe_params: {decoder.local_features: true}
    params: {policy.steps: 1000}
  equivact_lf_eef_global:
    base: equivact_text
    label: "EquivAct, local-feature decoder + eef and global channels"
    color: "#7f7f7f"
    recipe_params: {decoder.local_features: true}
    params: {head.velocity_input: local_eef, head.velocity_global: true, policy.steps: 1000}
artefacts:
  - name: h2
    title: "H2: the decoder's inputs in pre-training"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact_text_1k, equivact_eef_global, equivact_lf, equivact_lf_eef_global]
    setups: [original, rot, scale, rot_scale]
