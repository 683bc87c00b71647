# H48: H47 found 5,000 pre-training steps at the shipped batch of 8 as good as H43's 5,000 of 16 on Object
# Covering, at a third of its cost. Does the same hold on the other two tasks, where H45 and H46 ran the
# steps at 16 pairs? Cloth Folding and Box Closing, study seed 0, seeds 0-2, ten episodes, the shipped
# EquivAct beside it on the same data and scenes (H35's and H34's cells), paired within one run:
#   equivbench compare results/h48-cloth-box-five-times-the-steps results/h48-cloth-box-five-times-the-steps --match equivact=equivact_steps5x
study: h48-cloth-box-five-times-the-steps
title: "H48: Cloth Folding and Box Closing with five times the pre-training steps at the shipped batch"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
  tasks:
    box_close: {pretrain: 2000}
variants:
  equivact_steps5x:
    base: equivact
    label: "EquivAct, 5,000 pre-training steps of 8 pairs"
    color: "#17becf"
    recipe_params: {pretrain.steps: 5000, pretrain.batch: 8}
artefacts:
  - name: h48
    title: "H48: EquivAct on Cloth Folding and Box Closing, shipped and five times the pre-training steps"
    tasks: [cloth_fold, box_close]
    methods: [equivact, equivact_steps5x]
    setups: [original, rot, scale, rot_scale]
