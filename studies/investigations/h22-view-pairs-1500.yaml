# H22: view pairs with five times the pre-training steps. H20's view pairs lifted Object Covering's Rot
# from 0.49 to 0.72 at 300 steps; the paper's instance pairs reached 0.59 at 1,500 steps (H11) and 0.76
# at 3,000 on five times the data (H15). If the view is what the pairs must teach and the budget is what
# limits it, view pairs at 1,500 steps close more of the gap (rot_view, the camera turned with the scene,
# scored 0.94 in H10). Same data as H20 (the cached view-pair dataset), same seeds and evaluation scenes;
# compare with `equivbench compare results/h20-view-pairs results/h22-view-pairs-1500
# --match equivact=equivact_pre1500` and against H11 with `--match equivact_pre1500=equivact_pre1500`.
study: h22-view-pairs-1500
title: "H22: view pairs, 1,500 pre-training steps"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
tasks_config:
  object_cover: {pretrain.pairs: views}
variants:
  equivact_pre1500:
    base: equivact
    label: "EquivAct, view pairs, 1,500 pre-training steps"
    color: "#843c39"
    recipe_params: {pretrain.steps: 1500}
artefacts:
  - name: h22
    title: "H22: view pairs, 1,500 pre-training steps"
    tasks: [object_cover]
    methods: [equivact_pre1500]
    setups: [original, rot, rot_view]
