# Hypothesis 1 of the fidelity investigation (results/reference/investigations/README.md): the velocity
# branch cannot see where the end-effector is. The paper's read-out (local features only, read at the
# point nearest each end-effector) against the same heads fed each end-effector's offsets y~^e - x~_n
# and its position y~^e as extra vector channels (head.velocity_input: local_eef), which keeps the
# policy exactly SIM(3)-equivariant; and with it, two further candidates: four cached point draws per
# frame (hypothesis 4) and the global feature Theta_R as more channels. Frozen pre-trained encoder,
# three training seeds.
study: h1-eef-channels
title: "H1: end-effector channels in the velocity branch"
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
  equivact_eef:
    base: equivact_text
    label: "EquivAct + eef channels"
    color: "#8c564b"
    params: {head.velocity_input: local_eef, policy.steps: 1000}
  equivact_eef_draws:
    base: equivact_text
    label: "EquivAct + eef channels, 4 cached draws"
    color: "#e377c2"
    params: {head.velocity_input: local_eef, policy.cache_draws: 4, policy.steps: 1000}
  equivact_eef_global:
    base: equivact_text
    label: "EquivAct + eef and global channels"
    color: "#17becf"
    params: {head.velocity_input: local_eef, head.velocity_global: true, policy.steps: 1000}
artefacts:
  - name: h1
    title: "H1: the paper's velocity read-out against end-effector channels"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact_text_1k, equivact_eef, equivact_eef_draws, equivact_eef_global]
    setups: [original, rot, scale, rot_scale]
