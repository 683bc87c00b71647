# H39: one training seed in three fails closed loop (H10, H15, H22, H37), and a seed draws both the
# encoder's pre-training and the heads' training. Which of the two carries the failure? H37's seed 2
# (mixed pairs on Object Covering) fails every setup but Original (Rot 0.39, Rot+Scale 0.10) where seeds 0
# and 1 reach 0.87-0.89 under Rot. Heads of seeds 0 and 1 trained on seed 2's encoder, and heads of seeds 1
# and 2 on seed 0's encoder (`pretrain_seed`), tell whether the failure follows the encoder or the heads.
# Everything else is H37's (its data, encoders and seed-matched cells come from its cache; run with
# --results pointing at H37's results folder's parent so that the cache is shared). The pairs that
# re-train nothing (head s on encoder s) are re-evaluated under the variants' names and must equal H37's.
study: h39-failing-seed-encoder-or-heads
title: "H39: the failing seed, the encoder's or the heads'? (H37's Object Covering)"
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
variants:
  equivact_enc0:
    base: equivact
    label: "EquivAct, heads on seed 0's encoder"
    color: "#8c564b"
    pretrain_seed: 0
  equivact_enc2:
    base: equivact
    label: "EquivAct, heads on seed 2's encoder"
    color: "#e377c2"
    pretrain_seed: 2
artefacts:
  - name: h39
    title: "H39: heads of each seed on the encoders of seeds 0 and 2"
    tasks: [object_cover]
    methods: [equivact_enc0, equivact_enc2]
    setups: [original, rot, scale, rot_scale]
