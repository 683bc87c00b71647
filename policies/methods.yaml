# The paper's eight methods as named configurations of policy plugins (docs/design/networks.md section 8).
# A study names methods by these keys; `equivbench plugins` lists each plugin's accepted parameters.
# A parameter value is a scalar, or a per-profile mapping {smoke: .., quick: .., paper: ..}; `params`
# and `recipe_params` may be a list of mappings, merged in order.
# Colours are fixed per method so that every figure uses the same one.
#
# Sizes per profile (docs/design/networks.md section 11), shared through YAML anchors: only `methods` is read as
# the catalogue, the other top-level keys hold the shared blocks.
encoder_sizes: &encoder_sizes
  encoder.hidden: {smoke: 8, quick: 16, paper: 32}
  encoder.out_channels: {smoke: 8, quick: 16, paper: 32}
  encoder.blocks: {smoke: 1, quick: 2, paper: 4}
  encoder.knn: {smoke: 4, quick: 8, paper: 8}
  encoder.points: {smoke: 64, quick: 256, paper: 1024}
  twin.width: {smoke: 12, quick: 20, paper: 40}
psi_recipe: &psi_recipe
  encoder.hidden: {smoke: 8, quick: 16, paper: 32}
  encoder.out_channels: {smoke: 8, quick: 16, paper: 32}
  encoder.blocks: {smoke: 1, quick: 2, paper: 4}
  encoder.knn: {smoke: 4, quick: 8, paper: 8}
  encoder.points: {smoke: 64, quick: 256, paper: 1024}
  twin.width: {smoke: 12, quick: 20, paper: 40}
  decoder.hidden: {smoke: 16, quick: 64, paper: 128}
  decoder.blocks: 1
  decoder.out_dim: {smoke: 8, quick: 16, paper: 32}
  nce.points: {smoke: 32, quick: 256, paper: 4096}
  nce.tau: 0.07
  # [ours] The quick budget (docs/policies.md): 5,000 steps at 3e-3 on the paper's 200 cloth pre-training
  # episodes (the quick studies' data). Five times the 1,000 steps of H34 lift Object Covering's and Box
  # Closing's Rot and Rot+Scale by 0.13-0.34 beyond noise (H47, H48); 300 steps at 1e-3 on 40 episodes,
  # an earlier budget, scored as the encoder's random initialisation (H32).
  pretrain.steps: {smoke: 5, quick: 5000, paper: 20000}
  pretrain.batch: {smoke: 2, quick: 8, paper: 16}
  pretrain.lr: {smoke: 0.001, quick: 0.003, paper: 0.0003}
# [ours] Cloth Folding's quick budget (docs/policies.md): 5,000 steps of 16 pairs, about twice the cost of
# 5,000 steps of 8. On Cloth Folding 16 pairs a step lift Scale and Rot+Scale (H51: 0.85 / 0.77 -> 0.98 / 0.90
# at 2,500 steps of 16; H46 at 5,000 steps of 16: 0.89 / 0.95), where every 8-pair budget measured keeps
# Rot+Scale at 0.77-0.82 (H48-H50). On six seeds 2,500 steps left two weak encoders, whatever heads were
# trained on them (H68b, H69: Scale 0.88, Rot+Scale 0.86), and 5,000 steps none (H70: 0.97 / 0.95, every
# seed at 0.91 or more); on Box Closing the same budget loses the far view (H52: Rot 0.92 -> 0.83),
# so Box Closing keeps 5,000 steps of 8. Object Covering's quick budget: 10,000 steps of 8 (twice the cost),
# which hold the far view on every seed (H53, H55: Rot 0.86 -> 0.98, Rot+Scale 0.81 -> 0.95, Scale 0.99 ->
# 0.92, on the backends that keep a held node on the floor; 5,000 steps of 16 reach 0.87 / 0.87, H43). The
# paper profile trains 20,000 steps of 16 pairs everywhere.
psi_task_budget: &psi_task_budget
  cloth_fold: {pretrain.steps: {quick: 5000}, pretrain.batch: {quick: 16}}
  object_cover: {pretrain.steps: {quick: 10000}}
# The fused VN kernels, edge layer and VN-LeakyReLU (docs/performance.md, "Fused kernels"): the same
# functions as the LibTorch reference, rounded differently, about 2x per paper-size pre-training and
# policy step. The paper and quick profiles use them in every method of the equivact plugin (pre-training,
# feature caching, training, acting; quick pre-training since plugin 1.1.0, which re-keyed every cell of the
# plugin anyway: 1.6x per quick pre-training step). Smoke keeps the reference path, so that the smoke
# studies of the test suite run it end to end.
fused_kernels: &fused_kernels
  nn.kernels: {quick: fused, paper: fused}
# The policy stage (feature caching, head training, acting) of the quick profile runs the fused kernels
# since the fused VN-LeakyReLU: 1.3x per quick head-training step at the paper's head widths (BM_PolicyStep).
fused_policy_kernels: &fused_policy_kernels
  nn.kernels: {quick: fused, paper: fused}
# [ours] The recipe that ships (docs/policies.md, results/reference/investigations/): the decoder also reads
# the features of the observed point nearest each query, and the velocity branch gets each end-effector's
# offsets and position and the global feature as extra channels (all SIM(3)-equivariant).
local_decoder: &local_decoder
  decoder.local_features: true
eef_heads: &eef_heads
  head.velocity_input: local_eef
  head.velocity_global: true
# [ours] The quick profile's heads have the paper profile's widths since H27-H27c (the quick 32 / 16 were
# too narrow to read Box Closing out of the frozen features: Rot and Scale +0.3 beyond noise, H27b).
frozen_heads: &frozen_heads
  head.velocity_hidden: {smoke: 8, quick: 64, paper: 64}
  head.gripper_hidden: {smoke: 8, quick: 32, paper: 32}
  policy.steps: {smoke: 10, quick: 3000, paper: 20000}
  policy.batch: {smoke: 4, quick: 16, paper: 32}
  policy.lr: 0.001
pointnet_sizes: &pointnet_sizes
  pointnet.a: {smoke: 32, quick: 32, paper: 64}
  pointnet.b: {smoke: 64, quick: 64, paper: 128}
  pointnet.global: {smoke: 256, quick: 256, paper: 1024}
  pointnet.tnets: {smoke: false, quick: false, paper: true}
  head.h1: {smoke: 128, quick: 128, paper: 512}
  head.h2: {smoke: 128, quick: 128, paper: 256}
  policy.points: {smoke: 64, quick: 256, paper: 1024}
  policy.steps: {smoke: 10, quick: 3000, paper: 20000}
  policy.batch: {smoke: 4, quick: 16, paper: 32}
  policy.lr: 0.001
point_recipe: &point_recipe
  twin.width: {smoke: 12, quick: 20, paper: 40}
  encoder.blocks: {smoke: 1, quick: 2, paper: 4}
  encoder.knn: {smoke: 4, quick: 8, paper: 8}
  encoder.points: {smoke: 64, quick: 256, paper: 1024}
  proj.dim: {smoke: 8, quick: 16, paper: 32}
  nce.points: {smoke: 32, quick: 256, paper: 4096}
  nce.tau: 0.07
  pretrain.steps: {smoke: 5, quick: 300, paper: 20000}
  pretrain.batch: {smoke: 2, quick: 8, paper: 16}
  pretrain.lr: {smoke: 0.001, quick: 0.001, paper: 0.0003}
# PointContrast's own kind of backbone (docs/policies.md): a sparse-convolution U-Net of the Res16UNet
# family on voxelised clouds. The paper profile uses PointContrast's Res16UNet34C (37.85 M weights) at
# 1 cm voxels; quick and smoke a smaller member of the family at a fraction of its widths. [ours] The
# voxel edge: PointContrast's 2.5 cm was for rooms; our objects are 0.1-0.3 m across, so 1 cm at 1,024
# points (and coarser where fewer points are drawn) keeps a few points per voxel and the coarsest stride
# (16 voxels) about the object's size.
unet_recipe: &unet_recipe
  unet.layout: {smoke: res16unet14a, quick: res16unet14a, paper: res16unet34c}
  unet.width_divisor: {smoke: 8, quick: 4, paper: 1}
  unet.channels: {smoke: 8, quick: 16, paper: 32}
  unet.voxel: {smoke: 0.03, quick: 0.015, paper: 0.01}
  encoder.points: {smoke: 64, quick: 256, paper: 1024}
  nce.points: {smoke: 32, quick: 256, paper: 4096}
  nce.tau: 0.07
  pretrain.steps: {smoke: 5, quick: 300, paper: 20000}
  pretrain.batch: {smoke: 2, quick: 8, paper: 16}
  pretrain.lr: {smoke: 0.001, quick: 0.001, paper: 0.0003}
contrast_heads: &contrast_heads
  head.h1: {smoke: 128, quick: 128, paper: 512}
  head.h2: {smoke: 128, quick: 128, paper: 256}
  policy.steps: {smoke: 10, quick: 3000, paper: 20000}
  policy.batch: {smoke: 4, quick: 16, paper: 32}
  policy.lr: 0.001
methods:
  equivact:
    label: EquivAct
    doc: "VN SIM(3) encoder pre-trained with PointInfoNCE through the implicit decoder (with local features); frozen; equivariant heads with end-effector and global channels"
    plugin: equivact
    color: "#d62728"
    recipe: vn_psi
    recipe_params: [*psi_recipe, *local_decoder, *fused_kernels]
    task_recipe_params: *psi_task_budget
    params: [*frozen_heads, *eef_heads, *fused_policy_kernels]
  equivact_text:
    label: EquivAct (paper's text)
    doc: "the literal reading of the paper: decoder on the global latent only, velocity from the local features only"
    plugin: equivact
    color: "#ff9896"
    recipe: vn_psi
    recipe_params: [*psi_recipe, *fused_kernels]
    task_recipe_params: *psi_task_budget
    params: [*frozen_heads, *fused_policy_kernels]
  pointnet_bc:
    label: PointNet+BC
    doc: "PointNet encoder and MLP head trained end to end on the demonstrations"
    plugin: pointnet_bc
    color: "#1f77b4"
    params: *pointnet_sizes
  pointnet_bc_aug:
    label: PointNet+BC_aug
    doc: "PointNet+BC on demonstrations augmented by yaw, non-uniform scale and translation"
    plugin: pointnet_bc
    color: "#aec7e8"
    params: [*pointnet_sizes, {augment: true}]
  pointcontrast_bc:
    label: PointContrast+BC
    doc: "sparse-convolution U-Net (Res16UNet family) pre-trained with point-level PointInfoNCE; frozen; MLP head"
    plugin: pointcontrast_bc
    color: "#2ca02c"
    recipe: unet_point
    recipe_params: *unet_recipe
    params: *contrast_heads
  pointcontrast_aug_bc:
    label: PointContrast_aug+BC
    doc: "PointContrast+BC with independent pose augmentation of each pair member in pre-training"
    plugin: pointcontrast_bc
    color: "#98df8a"
    recipe: unet_point_aug
    recipe_params: *unet_recipe
    params: *contrast_heads
  pointcontrast_twin_bc:
    label: PointContrast+BC (twin)
    doc: "PointContrast+BC on the scalar twin of our VN encoder instead of the U-Net (the earlier substitution)"
    plugin: pointcontrast_bc
    color: "#8c564b"
    recipe: twin_point
    recipe_params: *point_recipe
    params: *contrast_heads
  pointcontrast_twin_aug_bc:
    label: PointContrast_aug+BC (twin)
    doc: "PointContrast_aug+BC on the scalar twin"
    plugin: pointcontrast_bc
    color: "#c49c94"
    recipe: twin_point_aug
    recipe_params: *point_recipe
    params: *contrast_heads
  equivact_no_pretrain:
    label: Ours w/o pre-training
    doc: "EquivAct's encoder from random initialisation, trained end to end with the heads"
    plugin: equivact
    color: "#ff7f0e"
    params: [*encoder_sizes, *frozen_heads, *eef_heads, *fused_policy_kernels, {policy.train_encoder: true}]
  equivact_no_equiv:
    label: Ours w/o equivariance
    doc: "scalar twin encoder and scalar heads of similar size, pre-trained through the scalar decoder"
    plugin: equivact
    color: "#9467bd"
    recipe: twin_psi
    recipe_params: [*psi_recipe, *local_decoder, *fused_kernels]
    task_recipe_params: *psi_task_budget
    params: [*frozen_heads, *eef_heads, *fused_policy_kernels]
  equivact_no_equiv_aug:
    label: Ours w/o equivariance + aug
    doc: "as w/o equivariance, with pose and scale augmentation of each pair member in pre-training"
    plugin: equivact
    color: "#c5b0d5"
    recipe: twin_psi_aug
    recipe_params: [*psi_recipe, *local_decoder, *fused_kernels]
    task_recipe_params: *psi_task_budget
    params: [*frozen_heads, *eef_heads, *fused_policy_kernels]
