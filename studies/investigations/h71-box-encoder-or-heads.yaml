# H71: after H70b the one task-setup of twelve outside the 0.1 on six seeds is Box Closing's Rot+Scale (0.86
# against 0.97 in Original), its lowest seeds 4 (Rot 0.70, Rot+Scale 0.71) and 3 (0.82 / 0.90). H69 found
# Cloth Folding's weak seeds to be their encoders'; here the same cross on Box Closing: heads of seeds 0, 3
# and 4 on seed 0's encoder (Rot+Scale 0.88) and on seed 4's (0.71), through `pretrain_seed`, on H68b's
# data and encoders (run with --results pointing at its results root). The pairs that re-train nothing
# (heads 0 on encoder 0, heads 4 on encoder 4) must equal H68b's episodes.
study: h71-box-encoder-or-heads
title: "H71: Box Closing's weak seed, the encoder's or the heads'? (H68b's boxes)"
profile: quick
backend: bullet
seeds: [0, 3, 4]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 50
  pretrain: 200
  tasks:
    box_close: {pretrain: 2000}
variants:
  equivact_enc0:
    base: equivact
    label: "EquivAct, heads on seed 0's encoder"
    color: "#8c564b"
    pretrain_seed: 0
  equivact_enc4:
    base: equivact
    label: "EquivAct, heads on seed 4's encoder"
    color: "#e377c2"
    pretrain_seed: 4
artefacts:
  - name: h71
    title: "H71: heads of seeds 0, 3 and 4 on the Box Closing encoders of seeds 0 and 4"
    tasks: [box_close]
    methods: [equivact_enc0, equivact_enc4]
    setups: [original, rot, scale, rot_scale]
