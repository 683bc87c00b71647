# H45: H43's budget (5,000 pre-training steps of 16 pairs, ten times the shipped pairs) on Box Closing,
# whose Rot and Rot+Scale are short at the shipped budget (0.95 / 0.75 / 0.98 / 0.77, H34, study seed 0;
# the quick reference's cells) and whose Rot did not follow more steps on 40 episodes at 1e-3 (H16, H17).
# Seeds 0-2, ten episodes, the quick studies' 2,000 snapshots. The control is the shipped `equivact` on
# the same data and scenes (H34's `equivact_pre1000_lr3e3`, the same recipe):
#   equivbench run studies/investigations/h45-box-ten-times-the-pairs.yaml
study: h45-box-ten-times-the-pairs
title: "H45: Box Closing with ten times the pre-training pairs"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 2000
variants:
  equivact_pairs10x:
    base: equivact
    label: "EquivAct, 5,000 pre-training steps of 16 pairs"
    color: "#8c564b"
    recipe_params: {pretrain.steps: 5000, pretrain.batch: 16}
artefacts:
  - name: h45
    title: "H45: EquivAct on Box Closing, ten times the pre-training pairs"
    tasks: [box_close]
    methods: [equivact_pairs10x]
    setups: [original, rot, scale, rot_scale]
