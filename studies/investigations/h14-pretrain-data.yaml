# H11 gave five times more pre-training steps on the same 40 pre-training episodes: two Object Covering
# seeds gained a third of their Rot gap and the third lost its Original reward. H13 found one encoder in
# three view-robust at the quick budget. If the encoders overfit the few instances of 40 episodes (the
# paper pre-trains on 200 per cloth task), more distinct instances, at the same 1,500 steps, should make
# view robustness the rule. Compare with H11's equivact_pre1500 (same seeds, same demonstrations).
study: h14-pretrain-data
title: "H14: five times more pre-training episodes (200, the paper's count) at 1,500 steps"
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
  equivact_pre1500:
    base: equivact
    label: "EquivAct, 1,500 pre-training steps"
    color: "#843c39"
    recipe_params: {pretrain.steps: 1500}
artefacts:
  - name: h14
    title: "H14: 200 pre-training episodes, 1,500 steps"
    tasks: [object_cover]
    methods: [equivact_pre1500]
    setups: [original, rot]
