# H44: in H42 the three encoders' policies failed the same Rot episodes (yaw 120, 189 and 243 deg, and
# 70 deg for two of them) and solved the rest, whatever the seed: is Rot a question of how far the scene
# is turned from the demonstrations' view? Object Covering, H37/H42's mixed-pair encoders (the shipped
# budget, study seed 0), seeds 0-5, forty Rot episodes each (the first ten are H37's and H42's scenes),
# binned by the yaw's distance from the demonstrations' view:
#   equivbench run studies/investigations/h44-rot-reward-by-yaw.yaml
#   equivbench strata results/h44-rot-reward-by-yaw --by psi --cuts 1.0472,2.0944,3.1416,4.1888,5.2360
study: h44-rot-reward-by-yaw
title: "H44: Object Covering's Rot reward by the scene's yaw"
profile: quick
backend: bullet
seeds: [0, 1, 2, 3, 4, 5]
episodes: 40
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
tasks_config:
  object_cover: {pretrain.pairs: mixed}
artefacts:
  - name: h44
    title: "H44: EquivAct on Object Covering under Rot, forty yaws"
    tasks: [object_cover]
    methods: [equivact]
    setups: [rot]
