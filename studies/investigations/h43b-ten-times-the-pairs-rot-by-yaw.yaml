# H43b: H43's policies (5,000 pre-training steps of 16 pairs, Object Covering, study seed 0) and H35's (the
# shipped budget, the same data) in forty Rot scenes, binned as H44 by how far each is turned from the
# demonstrations' view; the first ten are H43's and H35's:
#   equivbench run studies/investigations/h43b-ten-times-the-pairs-rot-by-yaw.yaml
#   equivbench strata results/h43b-ten-times-the-pairs-rot-by-yaw --by angle:psi --cuts 45,90,135
#   equivbench compare results/h43b-ten-times-the-pairs-rot-by-yaw results/h43b-ten-times-the-pairs-rot-by-yaw --match equivact=equivact_pairs10x
study: h43b-ten-times-the-pairs-rot-by-yaw
title: "H43b: H43's and H35's policies under Rot, forty yaws"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 40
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
    title: "H43b: EquivAct on Object Covering under Rot, forty yaws, shipped and ten times the pairs"
    tasks: [object_cover]
    methods: [equivact, equivact_pairs10x]
    setups: [rot]
