# H24: fine-tuning that keeps what pre-training taught. H23 trained the pre-trained encoder on with the
# heads at the heads' learning rate: Cloth Folding and Box Closing gained what random initialisation
# gains, and Object Covering lost the frozen encoder's Rot and Scale (0.21 / 0.58 against 0.49 / 0.91).
# If the full learning rate is what trains the pre-trained robustness away, the encoder at a tenth of
# it (`policy.encoder_lr_scale: 0.1`) should keep Object Covering near the frozen rows. Object Covering
# first, where H23 lost; the frozen and full-rate rows are H23's (the same keys, from the cache).
study: h24-gentle-fine-tune
title: "H24: the pre-trained encoder fine-tuned at a tenth of the heads' learning rate"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
variants:
  equivact_finetune:
    base: equivact
    label: "EquivAct, encoder trained on with the heads"
    color: "#8c564b"
    params: {policy.train_encoder: true}
  equivact_finetune_lr01:
    base: equivact
    label: "EquivAct, encoder trained on at 0.1 of the heads' rate"
    color: "#e377c2"
    params: {policy.train_encoder: true, policy.encoder_lr_scale: 0.1}
artefacts:
  - name: h24
    title: "H24: frozen, fine-tuned at full and at a tenth of the rate"
    tasks: [object_cover]
    methods: [equivact, equivact_finetune, equivact_finetune_lr01]
    setups: [original, rot, scale, rot_scale]
