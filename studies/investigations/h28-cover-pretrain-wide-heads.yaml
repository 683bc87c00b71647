# H28: the two levers that helped Object Covering's Rot, together. H15 (200 pre-training episodes, the
# paper's count, at 3,000 steps) raised the mean Rot from 0.49 to 0.76 with the former 32 / 16 heads;
# H27 (the paper's head widths) gave one encoder its best Rot (0.88) and no mean change. With the quick
# profile now at the paper's head widths (and the fused policy kernels), does H15's pre-training bring
# every seed's Rot and Rot+Scale to the bar? The control, the shipped recipe on the same seeds, is
# h28b-control-shipped-cover.yaml (40 episodes, 300 steps; seed 0 shared with the quick reference run).
study: h28-cover-pretrain-wide-heads
title: "H28: 200 pre-training episodes at 3,000 steps, with the paper's head widths (Object Covering)"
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
    label: "EquivAct, 200 episodes and 3,000 pre-training steps"
    color: "#843c39"
    recipe_params: {pretrain.steps: 3000}
artefacts:
  - name: h28
    title: "H28: 200 pre-training episodes, 3,000 steps, heads 64 / 32"
    tasks: [object_cover]
    methods: [equivact_pre3000]
    setups: [original, rot, scale, rot_scale]
