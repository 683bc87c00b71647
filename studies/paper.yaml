# Closest to the paper: its data sizes (200 pre-training episodes per cloth task, 20k box snapshots,
# 50 demonstrations), three seeds, 50 episodes per cell. Its cost: `equivbench plan studies/paper.yaml
# --estimate` (815 core-hours on the reference machine before PointContrast's U-Net, about 1,500 projected
# with it: docs/performance.md); beyond one machine: docs/cluster.md.
study: paper
title: "EquivBench paper study: Fig. 5, Fig. 6 and Table I at the paper profile"
profile: paper
backend: bullet
seeds: [0, 1, 2]
episodes: 50
data:
  demos: 50
  pretrain: 200
  tasks:
    box_close: {pretrain: 20000}
include: [fig5-baselines.yaml, fig6-ablations.yaml, table1-real-protocol.yaml]
