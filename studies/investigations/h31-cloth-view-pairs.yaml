# H31: does pre-training teach the encoder to forget a cloth's proportions? H30 found that the frozen
# EquivAct fails the cloths longer along the fold (y / x >= 1.1) in every setup (0.19-0.45) while the
# encoder trained end to end folds them (0.98-1.00), and that ten times the pre-training steps (H29) leaves
# them where they were. The paper's pairs are two instances of different non-uniform scale, so PointInfoNCE
# asks corresponding points to have the same feature whatever the proportions. Here every pair is one
# instance under two cameras (`pretrain.pairs: views`, H20): nothing asks for invariance to proportions.
# If that invariance is what stalls the carry, the long cloths fold. Twenty episodes per cell (twice the
# long cloths of ten); compare with the control h31b-control-cloth-proportions.yaml, which has the same
# demonstrations, seeds and evaluation scenes:
#   equivbench compare results/h31b-control-cloth-proportions results/h31-cloth-view-pairs
#   equivbench strata results/h31-cloth-view-pairs --by scale_cloth_y/scale_cloth_x --cuts 0.909,1.1
study: h31-cloth-view-pairs
title: "H31: Cloth Folding pre-trained on pairs of one instance under two views"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 20
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
tasks_config:
  cloth_fold: {pretrain.pairs: views}
artefacts:
  - name: h31
    title: "H31: view pairs on Cloth Folding"
    tasks: [cloth_fold]
    methods: [equivact]
    setups: [original, scale, rot_scale]
