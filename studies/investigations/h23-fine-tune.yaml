# H23: the frozen encoder is what limits EquivAct at the quick budget. In the quick reference report
# (one seed) "Ours w/o pre-training", the same encoder trained end to end from random initialisation with
# the same heads, beats the frozen pre-trained EquivAct in Box Closing in every setup (Rot 0.83 against
# 0.60) and in Cloth Folding Rot+Scale (0.98 against 0.74), although the paper's ablation says the
# opposite. If the 300-step encoder's features are what the heads cannot get past, training the
# pre-trained encoder on with the heads (`policy.train_encoder: true`, initialised from the same
# checkpoint; the paper freezes it) should score at least as well as either. Three seeds, the three
# tasks; the frozen rows have H21b's keys in Object Covering and Box Closing (reused from the cache where
# it still holds them). 150 cells, about 75 minutes on two cores.
study: h23-fine-tune
title: "H23: the pre-trained encoder trained on with the heads"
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
  equivact_finetune:
    base: equivact
    label: "EquivAct, encoder trained on with the heads"
    color: "#8c564b"
    params: {policy.train_encoder: true}
artefacts:
  - name: h23
    title: "H23: frozen, fine-tuned and from-scratch encoders"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact, equivact_finetune, equivact_no_pretrain]
    setups: [original, rot, scale, rot_scale]
