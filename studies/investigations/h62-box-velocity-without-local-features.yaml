# H62: without the global feature Theta_R the velocity branch loses Box Closing's turned scenes (H61: Rot
# 0.88 -> 0.46, Rot+Scale 0.83 -> 0.40, Original 1.00 -> 0.97), so Theta_R, the mean of V over the visible
# points, is what carries the policy across views. The local features V at the nearest point are the other
# input the far view changes. If they are what the far view breaks, a velocity branch without them (the
# end-effector channels and Theta_R only, `head.velocity_local: false`, read at the nearest point as
# before) holds Rot and Rot+Scale at least as well as the shipped one. The shipped encoders (H58's, cached),
# new heads; study seed 0, seeds 0-2, ten episodes, paired:
#   equivbench compare results/h62-box-velocity-without-local-features results/h62-box-velocity-without-local-features --match equivact=equivact_no_local
study: h62-box-velocity-without-local-features
title: "H62: Box Closing with a velocity branch that reads no local features"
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
  equivact_no_local:
    base: equivact
    label: "EquivAct, velocity branch on Theta_R and the end-effector channels"
    color: "#17becf"
    params: {head.velocity_local: false}
artefacts:
  - name: h62
    title: "H62: EquivAct on Box Closing, velocity branch with and without the local features"
    tasks: [box_close]
    methods: [equivact, equivact_no_local]
    setups: [original, rot, scale, rot_scale]
