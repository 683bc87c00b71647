# H29's control: the shipped recipe (300 pre-training steps on the reference kernels, heads 64 / 32) on
# Cloth Folding and Box Closing with H29's seeds and demonstrations. Seed 0 is the quick study's own
# cells when both run on one results root.
study: h29b-control-shipped-cloth-box
title: "H29 control: the shipped EquivAct on Cloth Folding and Box Closing, three seeds"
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
artefacts:
  - name: h29b
    title: "H29 control: the shipped EquivAct"
    tasks: [cloth_fold, box_close]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
