# Fig. 6 of the paper: EquivAct against its ablations.
study: fig6-ablations
title: "Fig. 6: ablations"
profile: quick
backend: bullet
episodes: {smoke: 2, quick: 10, paper: 50}
data:
  demos: {smoke: 2, quick: 50, paper: 50}
  pretrain: {smoke: 4, quick: 200, paper: 200}
  tasks:
    box_close: {pretrain: {smoke: 8, quick: 2000, paper: 20000}}
artefacts:
  - name: fig6
    title: "Fig. 6: EquivAct and its ablations"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact, equivact_text, equivact_no_pretrain, equivact_no_equiv, equivact_no_equiv_aug]
    setups: [original, rot, scale, rot_scale]
    # The paper's claim about Fig. 6 (section V); "most under rotation" compares drops, not a threshold,
    # so it is printed as an estimate (a note), not tested.
    claims:
      - id: "(e)"
        statement: >-
          Removing pre-training or equivariance hurts (each ablation below EquivAct over tasks and setups,
          paired), most under rotation for covering and closing
        tests:
          - {paired: equivact_no_pretrain, minus: equivact, setups: [original, rot, scale, rot_scale], below: 0}
          - {paired: equivact_no_equiv, minus: equivact, setups: [original, rot, scale, rot_scale], below: 0}
          - {paired: equivact_no_equiv_aug, minus: equivact, setups: [original, rot, scale, rot_scale], below: 0}
        notes:
          - {largest_drop: equivact_no_equiv, from: equivact, tasks: [object_cover, box_close]}
