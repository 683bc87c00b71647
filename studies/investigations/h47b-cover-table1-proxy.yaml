# H47b: the Table I proxy (the real-robot protocol in simulation: pose within 20 cm and 15 deg, objects 4-6
# times larger) on Object Covering, where the quick reference's EquivAct scores 0.34 under `large` against
# the paper's real robot 0.82. H47's policies, shipped and five times the pre-training steps, on the same
# scenes; only evaluation cells run when H47's training cells are in the cache:
#   equivbench compare results/h47b-cover-table1-proxy results/h47b-cover-table1-proxy --match equivact=equivact_steps5x
study: h47b-cover-table1-proxy
title: "H47b: the Table I proxy on Object Covering, shipped and five times the pre-training steps"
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
  equivact_steps5x:
    base: equivact
    label: "EquivAct, 5,000 pre-training steps of 8 pairs"
    color: "#17becf"
    recipe_params: {pretrain.steps: 5000}
artefacts:
  - name: h47b
    title: "H47b: EquivAct on Object Covering under the real-robot protocol"
    tasks: [object_cover]
    methods: [equivact, equivact_steps5x]
    setups: [pos, large]
    paper:
      equivact: {object_cover: {large: 0.825}}
