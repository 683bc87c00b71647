# H15 brought every Object Covering seed to 0.99 in Original with 3,000 pre-training steps on enough
# data. Box Closing pre-trains on 2,000 snapshots of random flap angles (many distinct states already);
# H11's 1,500 steps lifted its Original from 0.63 to 0.74 but not Rot. Does 3,000 steps lift Box Closing
# further, in Original and under Rot? Same data and seeds as H10 and H11.
study: h16-box-pretrain-budget
title: "H16: Box Closing with 3,000 pre-training steps"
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
    box_close: {pretrain: 2000}
variants:
  equivact_pre3000:
    base: equivact
    label: "EquivAct, 3,000 pre-training steps"
    color: "#843c39"
    recipe_params: {pretrain.steps: 3000}
artefacts:
  - name: h16
    title: "H16: Box Closing, 3,000 pre-training steps"
    tasks: [box_close]
    methods: [equivact_pre3000]
    setups: [original, rot]
