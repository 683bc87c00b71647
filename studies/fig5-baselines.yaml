# Fig. 5 of the paper: EquivAct against the baselines on the three tasks and the four setups.
# Run at another profile with --profile (paper: three seeds, the paper's data sizes).
study: fig5-baselines
title: "Fig. 5: EquivAct against the baselines"
profile: quick
backend: bullet
episodes: {smoke: 2, quick: 10, paper: 50}
data:
  demos: {smoke: 2, quick: 50, paper: 50}
  pretrain: {smoke: 4, quick: 200, paper: 200}
  tasks:
    box_close: {pretrain: {smoke: 8, quick: 2000, paper: 20000}}
artefacts:
  - name: fig5
    title: "Fig. 5: EquivAct against the baselines"
    tasks: [cloth_fold, object_cover, box_close]
    # the last two rows: PointContrast's baselines on the scalar twin instead of its U-Net, to show what
    # the backbone changes (the claims read the U-Net rows)
    methods: [equivact, pointnet_bc, pointnet_bc_aug, pointcontrast_bc, pointcontrast_aug_bc,
              pointcontrast_twin_bc, pointcontrast_twin_aug_bc]
    setups: [original, rot, scale, rot_scale]
    # The paper's claims about Fig. 5 (section V), each threshold as a one-sided test over the tasks
    # (docs/study-files.md, "Claims"). Numbers are rewards in [0, 1].
    claims:
      - id: "(a)"
        statement: "All methods do well in Original (mean over tasks above 0.6 for each)"
        tests:
          - {mean: equivact, setup: original, above: 0.6}
          - {mean: pointnet_bc, setup: original, above: 0.6}
          - {mean: pointnet_bc_aug, setup: original, above: 0.6}
          - {mean: pointcontrast_bc, setup: original, above: 0.6}
          - {mean: pointcontrast_aug_bc, setup: original, above: 0.6}
      - id: "(b)"
        statement: >-
          PointNet+BC drops sharply under Rot, Scale and Rot+Scale (each more than 0.2 below its Original),
          and augmentation does not recover it (PointNet+BC_aug more than 0.1 below EquivAct, paired)
        tests:
          - {change: pointnet_bc, setup: rot, below: -0.2}
          - {change: pointnet_bc, setup: scale, below: -0.2}
          - {change: pointnet_bc, setup: rot_scale, below: -0.2}
          - {paired: pointnet_bc_aug, minus: equivact, setup: rot, below: -0.1}
          - {paired: pointnet_bc_aug, minus: equivact, setup: scale, below: -0.1}
          - {paired: pointnet_bc_aug, minus: equivact, setup: rot_scale, below: -0.1}
      - id: "(c)"
        statement: "PointContrast+BC holds under Rot (less than 0.1 below Original) but not under Scale (more than 0.2 below)"
        tests:
          - {change: pointcontrast_bc, setup: rot, above: -0.1}
          - {change: pointcontrast_bc, setup: scale, below: -0.2}
      - id: "(d)"
        statement: "EquivAct holds in all setups (each less than 0.1 below its Original)"
        tests:
          - {change: equivact, setup: rot, above: -0.1}
          - {change: equivact, setup: scale, above: -0.1}
          - {change: equivact, setup: rot_scale, above: -0.1}
