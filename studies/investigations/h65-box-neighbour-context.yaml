# H65: Box Closing's far view reaches the velocity through the global feature Theta_R, the mean of V over the
# visible points (H61, H62), and no change of pre-training or heads tried holds it (H58, H60, H63, H64). Every
# per-point feature V of the shipped encoder also carries, block by block, the mean over all visible points
# (VN-PointNet's context), so a change of view moves every V and hence Theta_R however little of the box it
# hides. If each block's context is instead the mean over the point's k nearest neighbours
# (`encoder.block_context: neighbours`), V describes a neighbourhood that looks alike from any side where it
# is seen, Theta_R is an average of such descriptors, and the far view moves it less. New encoders (the
# shipped budget otherwise) and heads; study seed 0, seeds 0-2, ten episodes, paired:
#   equivbench compare results/h65-box-neighbour-context results/h65-box-neighbour-context --match equivact=equivact_neighbour_context
study: h65-box-neighbour-context
title: "H65: Box Closing with an encoder whose blocks take their context from each point's neighbours"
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
  equivact_neighbour_context:
    base: equivact
    label: "EquivAct, encoder blocks with their neighbours' mean as context"
    color: "#17becf"
    recipe_params: {encoder.block_context: neighbours}
artefacts:
  - name: h65
    title: "H65: EquivAct on Box Closing, the encoder's block context over the cloud or over the neighbours"
    tasks: [box_close]
    methods: [equivact, equivact_neighbour_context]
    setups: [original, rot, scale, rot_scale]
