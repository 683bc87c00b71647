# Box Closing under the Bullet backend 1.1 flap speed limit (flap_max_speed 40 rad/s): in H1 and H2,
# 45-60 % of the Box Closing episodes of the variants that move their grippers ended as physics failures
# ("a flap spins faster than 100 rad/s") when a gripper wedged a flap against a wall. The same two
# recipes as H2, sketch-length demonstrations, three training seeds.
study: h5-flap-speed-limit
title: "Box Closing with the flap speed limit"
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
  equivact_lf_eef_global:
    base: equivact_text
    label: "EquivAct, local-feature decoder + eef and global channels"
    color: "#7f7f7f"
    recipe_params: {decoder.local_features: true}
    params: {head.velocity_input: local_eef, head.velocity_global: true, policy.steps: 1000}
artefacts:
  - name: h5
    title: "Box Closing, flap speed limit, sketch-length demonstrations"
    tasks: [box_close]
    methods: [equivact_text_1k, equivact_lf_eef_global]
    setups: [original, rot, scale, rot_scale]
