# H63: the velocity branch leans on the global feature Theta_R: without it Box Closing's Rot falls from 0.88
# to 0.46 (H61), without the local features it stays at 0.89 (H62). So the far view reaches the velocity
# mostly through Theta_R, the mean of V over the points the camera sees, and PointInfoNCE shapes Theta_R only
# through the decoder. A second PointInfoNCE term on the invariants of Theta_R (`nce.global_weight`: the two
# clouds of a pre-training pair, two instances under two cameras in one state, are positives, the batch's
# other pairs negatives) asks for a global feature that the view and the instance do not move. If that is
# what the far view needs, Rot and Rot+Scale rise toward Original. Weight 1 (the point term's), the shipped
# budget otherwise; new encoders and heads; study seed 0, seeds 0-2, ten episodes, paired:
#   equivbench compare results/h63-box-global-contrast results/h63-box-global-contrast --match equivact=equivact_global_nce
study: h63-box-global-contrast
title: "H63: Box Closing pre-trained with a contrastive term on the global feature"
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
  equivact_global_nce:
    base: equivact
    label: "EquivAct, PointInfoNCE also on Theta_R's invariants"
    color: "#17becf"
    recipe_params: {nce.global_weight: 1}
artefacts:
  - name: h63
    title: "H63: EquivAct on Box Closing, pre-trained with and without the global contrastive term"
    tasks: [box_close]
    methods: [equivact, equivact_global_nce]
    setups: [original, rot, scale, rot_scale]
