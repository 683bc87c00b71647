# The paper's eight methods as named configurations of policy plugins (networks.md section 8).
# A study names methods by these keys; `equivbench plugins` lists each plugin's accepted parameters.
# A parameter value is a scalar, or a per-profile mapping {smoke: .., quick: .., paper: ..}.
# Colours are fixed per method so that every figure uses the same one.
methods:
  equivact:
    label: EquivAct
    doc: "VN SIM(3) encoder pre-trained with PointInfoNCE through the implicit decoder; frozen; equivariant heads"
    plugin: equivact
    color: "#d62728"
    recipe: vn_psi
  pointnet_bc:
    label: PointNet+BC
    doc: "PointNet encoder and MLP head trained end to end on the demonstrations"
    plugin: pointnet_bc
    color: "#1f77b4"
  pointnet_bc_aug:
    label: PointNet+BC_aug
    doc: "PointNet+BC on demonstrations augmented by yaw, non-uniform scale and translation"
    plugin: pointnet_bc
    color: "#aec7e8"
  pointcontrast_bc:
    label: PointContrast+BC
    doc: "scalar twin backbone pre-trained with point-level PointInfoNCE; frozen; MLP head"
    plugin: pointcontrast_bc
    color: "#2ca02c"
    recipe: twin_point
  pointcontrast_aug_bc:
    label: PointContrast_aug+BC
    doc: "PointContrast+BC with independent pose augmentation of each pair member in pre-training"
    plugin: pointcontrast_bc
    color: "#98df8a"
    recipe: twin_point_aug
  equivact_no_pretrain:
    label: Ours w/o pre-training
    doc: "EquivAct's encoder from random initialisation, trained end to end with the heads"
    plugin: equivact
    color: "#ff7f0e"
  equivact_no_equiv:
    label: Ours w/o equivariance
    doc: "scalar twin encoder and scalar heads of similar size, pre-trained through the scalar decoder"
    plugin: equivact
    color: "#9467bd"
    recipe: twin_psi
  equivact_no_equiv_aug:
    label: Ours w/o equivariance + aug
    doc: "as w/o equivariance, with pose and scale augmentation of each pair member in pre-training"
    plugin: equivact
    color: "#c5b0d5"
    recipe: twin_psi_aug
