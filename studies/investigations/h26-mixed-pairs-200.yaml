# H26: view pairs and instance pairs, half and half, on the paper's 200 pre-training episodes. View pairs
# (H20) lifted Object Covering's Rot from 0.49 to 0.72 and teach nothing of non-uniform scale; mixing them
# half and half with the paper's instance pairs at 40 episodes (H21, 20 groups) kept neither gain, and
# H14 found 40 episodes too few distinct instances. With 100 groups each half has five times H21's
# instances: if H21 failed for want of instances, the mix now keeps Original and Scale and lifts Rot.
# Object Covering, four setups, the quick budget of 300 steps; the control with the paper's pairs on
# the same 200 episodes is h26b-control-instance-pairs-200.yaml (tasks_config sets the pairs of the whole
# study, so the two are two studies; compare with `equivbench compare results/h26b-control-instance-pairs-200
# results/h26-mixed-pairs-200`).
study: h26-mixed-pairs-200
title: "H26: view and instance pairs half and half on 200 pre-training episodes"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
tasks_config:
  object_cover: {pretrain.pairs: mixed}
artefacts:
  - name: h26
    title: "H26: mixed pairs on 200 pre-training episodes"
    tasks: [object_cover]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
