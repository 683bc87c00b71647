# The main job of ./run.sh: every artefact of the paper at the quick profile, one seed.
study: quick
title: "EquivBench quick study: Fig. 5, Fig. 6 and Table I at the quick profile"
profile: quick
backend: bullet
seeds: [0]
episodes: 10
data:
  # the paper's 50 demonstrations per task (since investigation H68; 20 before), which the Table I proxy
  # shares here (the paper's real robots learned from 20, as table1-real-protocol.yaml does alone)
  demos: 50
  pretrain: 200
  tasks:
    box_close: {pretrain: 2000}
include: [fig5-baselines.yaml, fig6-ablations.yaml, table1-real-protocol.yaml]
