# H69: on six seeds (H68b) Cloth Folding falls under Scale and Rot+Scale (0.88 / 0.86 against 1.00 in
# Original), almost all of it two training seeds: 3 (Scale 0.69, Rot+Scale 0.57) and 5 (0.74 / 0.89),
# where seeds 0-2 and 4 keep 0.86-0.99. H39 found Object Covering's failing seed to be its encoder's under
# rotation. Here the same cross on Cloth Folding: heads of seeds 0, 3 and 5 on seed 0's encoder (a good
# seed) and on seed 3's (the worst), through `pretrain_seed`. Everything else is H68b's (run with
# --results pointing at its results root so that data, encoders and the seed-matched heads come from its
# cache); the two pairs that re-train nothing (heads 0 on encoder 0, heads 3 on encoder 3) must equal
# H68b's episodes.
study: h69-cloth-scale-encoder-or-heads
title: "H69: Cloth Folding under Scale, the failing seeds' encoder or heads? (H68b's cloths)"
profile: quick
backend: bullet
seeds: [0, 3, 5]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 50
  pretrain: 200
variants:
  equivact_enc0:
    base: equivact
    label: "EquivAct, heads on seed 0's encoder"
    color: "#8c564b"
    pretrain_seed: 0
  equivact_enc3:
    base: equivact
    label: "EquivAct, heads on seed 3's encoder"
    color: "#e377c2"
    pretrain_seed: 3
artefacts:
  - name: h69
    title: "H69: heads of seeds 0, 3 and 5 on the Cloth Folding encoders of seeds 0 and 3"
    tasks: [cloth_fold]
    methods: [equivact_enc0, equivact_enc3]
    setups: [original, rot, scale, rot_scale]
