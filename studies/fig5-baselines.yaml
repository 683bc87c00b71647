# Fig. 5 of the paper: EquivAct against the baselines on the three tasks and the four setups.
# Run at another profile with --profile (paper: three seeds, the paper's data sizes).
study: fig5-baselines
title: "Fig. 5: EquivAct against the baselines"
profile: quick
backend: bullet
episodes: {smoke: 2, quick: 10, paper: 50}
data:
  demos: {smoke: 2, quick: 20, paper: 50}
  pretrain: {smoke: 4, quick: 40, paper: 200}
  tasks:
    box_close: {pretrain: {smoke: 8, quick: 2000, paper: 20000}}
artefacts:
  - name: fig5
    title: "Fig. 5: EquivAct against the baselines"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact, pointnet_bc, pointnet_bc_aug, pointcontrast_bc, pointcontrast_aug_bc]
    setups: [original, rot, scale, rot_scale]
