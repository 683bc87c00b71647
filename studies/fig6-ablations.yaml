# Fig. 6 of the paper: EquivAct against its ablations.
study: fig6-ablations
title: "Fig. 6: ablations"
profile: quick
backend: bullet
episodes: {smoke: 2, quick: 10, paper: 50}
data:
  demos: {smoke: 2, quick: 20, paper: 50}
  pretrain: {smoke: 4, quick: 40, paper: 200}
  tasks:
    box_close: {pretrain: {smoke: 8, quick: 2000, paper: 20000}}
artefacts:
  - name: fig6
    title: "Fig. 6: EquivAct and its ablations"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact, equivact_text, equivact_no_pretrain, equivact_no_equiv, equivact_no_equiv_aug]
    setups: [original, rot, scale, rot_scale]
