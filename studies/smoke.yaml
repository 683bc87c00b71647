# Every task x method x setup at toy sizes: checks the plumbing end to end (CI runs it).
study: smoke
title: "EquivBench smoke study (toy sizes: checks the plumbing, not the method)"
profile: smoke
backend: bullet
seeds: [0]
episodes: 1
data:
  demos: 2
  pretrain: 4
  tasks:
    box_close: {pretrain: 8}
include: [fig5-baselines.yaml, fig6-ablations.yaml, table1-real-protocol.yaml]
