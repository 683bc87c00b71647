# H43: at the shipped budget (1,000 pre-training steps of 8 pairs at 3e-3) what fails under rotation is
# the pre-trained encoder (H39), and no probe of the pre-training pairs tells the failing ones apart (H41,
# H42); the paper pre-trains on 20,000 steps of 16 pairs, 40 times as many pairs. Does a tenth of the
# paper's budget beyond the shipped one (5,000 steps of 16 pairs, 80,000 pairs) close Object Covering's Rot
# and Rot+Scale gap on the draw where the shipped recipe is weakest (study seed 0: 0.95 / 0.61 / 0.73 /
# 0.48, H35)? Seeds 0-2, ten episodes; the data cells are H35's (the quick reference's). The control is
# H35 (`h41-held-out-probe-instance-pairs.yaml` holds the same cells):
#   equivbench compare results/h41-held-out-probe-instance-pairs results/h43-cover-ten-times-the-pairs --match equivact=equivact_pairs10x
study: h43-cover-ten-times-the-pairs
title: "H43: Object Covering with ten times the pre-training pairs"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
variants:
  equivact_pairs10x:
    base: equivact
    label: "EquivAct, 5,000 pre-training steps of 16 pairs"
    color: "#8c564b"
    recipe_params: {pretrain.steps: 5000, pretrain.batch: 16}
artefacts:
  - name: h43
    title: "H43: EquivAct on Object Covering, ten times the pre-training pairs"
    tasks: [object_cover]
    methods: [equivact_pairs10x]
    setups: [original, rot, scale, rot_scale]
