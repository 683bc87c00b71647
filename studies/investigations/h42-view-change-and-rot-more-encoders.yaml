# H42: H41's probe on three more of H37's encoders (Object Covering, mixed view and instance pairs on the
# paper's 200 episodes, the shipped budget; study seed 0, so the data cells are H37's), with heads trained
# and evaluated in Original and Rot, so that six encoders (H37's seeds 0-2 and these 3-5) stand beside
# their Rot rewards. The probe's metrics are in each pre-training cell's curve (docs/results.md).
#   equivbench run studies/investigations/h42-view-change-and-rot-more-encoders.yaml
study: h42-view-change-and-rot-more-encoders
title: "H42: the held-out probe against Rot on six mixed-pair Object Covering encoders"
profile: quick
backend: bullet
seeds: [3, 4, 5]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
tasks_config:
  object_cover: {pretrain.pairs: mixed}
artefacts:
  - name: h42
    title: "H42: EquivAct on Object Covering, mixed pairs, seeds 3-5"
    tasks: [object_cover]
    methods: [equivact]
    setups: [original, rot]
