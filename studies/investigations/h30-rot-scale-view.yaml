# H30: is the Rot+Scale gap the view, as H10 found the Rot gap to be? At H28's and H29's pre-training
# budget (the paper's 200 pre-training episodes for Cloth Folding and Object Covering, Box Closing's 2,000
# snapshots, 3,000 steps) Rot+Scale is the setup left short in every task (0.67 / 0.59 / 0.78). The
# `rot_scale_view` setup draws Rot+Scale's scene and turns the camera with it, so its episodes are Scale
# episodes seen from Scale's viewpoint (test `Setups.TheViewSetupsDrawTheirSetupsSceneAndTurnOnlyTheCamera`).
# If the policies score their Scale reward there, the Rot+Scale gap is the change of view; if they score
# their Rot+Scale reward, something else breaks the symmetry. The cells other than rot_scale_view's are
# H28's and H29's (the same variants, data and seeds), so only the new setup's evaluations run.
study: h30-rot-scale-view
title: "H30: Rot+Scale with the camera turned with the scene"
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
    cloth_fold: {pretrain: 200}
    object_cover: {pretrain: 200}
    box_close: {pretrain: 2000}
variants:
  equivact_pre3000f:
    base: equivact
    label: "EquivAct, 3,000 pre-training steps on the fused kernels (H29)"
    color: "#843c39"
    recipe_params: {pretrain.steps: 3000, nn.kernels: fused}
  equivact_pre3000:
    base: equivact
    label: "EquivAct, 200 episodes and 3,000 pre-training steps (H28)"
    color: "#843c39"
    recipe_params: {pretrain.steps: 3000}
artefacts:
  - name: h30_cloth_box
    title: "H30: Rot+Scale with the camera turned, H29's policies"
    tasks: [cloth_fold, box_close]
    methods: [equivact_pre3000f]
    setups: [original, scale, rot_scale, rot_scale_view]
  - name: h30_cover
    title: "H30: Rot+Scale with the camera turned, H28's policies"
    tasks: [object_cover]
    methods: [equivact_pre3000]
    setups: [original, scale, rot_scale, rot_scale_view]
