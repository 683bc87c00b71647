# H41: does the correspondence accuracy over every held-out pre-training pair tell the encoders that fail
# under rotation from the ones that hold (H39: the failure is the encoder's)? This file is H35's Object
# Covering alone (the shipped EquivAct on the paper's instance pairs, study seed 0; the same cell keys as
# H35's), so its data and pre-training stages give H35's encoders and, from this revision on, the probe
# metrics `held_out_accuracy_all` / `_views` / `_instances` of each. The other encoders of H41 are H37's
# (mixed pairs, seed 0) and H38b's (instance pairs, study seed 1), from their own study files:
#   equivbench run studies/investigations/h41-held-out-probe-instance-pairs.yaml --stage data
#   equivbench run studies/investigations/h41-held-out-probe-instance-pairs.yaml --stage pretrain
#   (the same two for h37-mixed-pairs-paper-episodes.yaml and h38b-control-data-at-5-iterations.yaml)
# The rewards each encoder's heads score are H35's, H37's and H38b's (results/reference/investigations).
study: h41-held-out-probe-instance-pairs
title: "H41: the held-out probe on H35's Object Covering encoders"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
artefacts:
  - name: h41
    title: "H41: EquivAct on Object Covering (H35's cells)"
    tasks: [object_cover]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
