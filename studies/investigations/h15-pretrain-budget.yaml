# H14 gave Object Covering 200 pre-training episodes at 1,500 steps: the Rot gap shrank to 0.24 and the
# held-out accuracy doubled. With enough distinct instances, does twice the budget (3,000 steps) shrink
# the gap further, where H11's extra steps on 40 episodes did not help every seed? Same data and seeds
# as H14.
study: h15-pretrain-budget
title: "H15: 200 pre-training episodes at 3,000 steps"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
  tasks:
    object_cover: {pretrain: 200}
variants:
  equivact_pre3000:
    base: equivact
    label: "EquivAct, 3,000 pre-training steps"
    color: "#843c39"
    recipe_params: {pretrain.steps: 3000}
artefacts:
  - name: h15
    title: "H15: 200 pre-training episodes, 3,000 steps"
    tasks: [object_cover]
    methods: [equivact_pre3000]
    setups: [original, rot]
