# H37: H20's view pairs (one instance under two cameras) lifted Object Covering's Rot from 0.49 to 0.72 at
# the quick budget of its day but teach nothing about non-uniform scale; H21's half-and-half mix kept
# neither gain, with 10 groups of each kind in 40 episodes. The shipped recipe pre-trains on the paper's
# 200 episodes (100 groups) for 1,000 steps at 3e-3 and leaves Object Covering's Rot and Rot+Scale at 0.61
# and 0.48 (H35), the weakest cells of the matrix. With 50 groups of each kind, does the mix (view pairs
# in even groups, instance pairs in odd ones) lift Rot and Rot+Scale and keep Scale? Object Covering, the
# shipped EquivAct, seeds 0-2, ten episodes. The control is H35 (the same recipe on the instance pairs,
# the same demonstrations and evaluation scenes):
#   equivbench compare results/h35-cheaper-cloth-solver-policies results/h37-mixed-pairs-paper-episodes
study: h37-mixed-pairs-paper-episodes
title: "H37: view and instance pairs, half and half, on the paper's 200 episodes at the shipped budget"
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
artefacts:
  - name: h37
    title: "H37: EquivAct on Object Covering, mixed pre-training pairs on 200 episodes"
    tasks: [object_cover]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
