# Issue 13's episode loop: what fewer cloth position-solver iterations (cloth.piterations, 10 before the cloth tasks 1.1.0, 5 since)
# cost the experts, and save per episode. An evaluation episode of a cloth task is about three quarters
# Bullet's cloth solver, half of it PSolve_Links, whose cost is linear in the iterations. The oracle on both
# cloth tasks, four setups, twenty episodes; the artefact names no method, so nothing is trained:
#   equivbench run studies/investigations/speed-cloth-solver-iterations.yaml -j2
# The runs at 10, 3 and 2 iterations are this file with the two values changed (docs/performance.md,
# "The cloth solver's iterations").
study: speed-cloth-solver-iterations
title: "The experts with 5 cloth solver iterations"
profile: quick
backend: bullet
seeds: [0]
episodes: 20
oracle: true
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
tasks_config:
  cloth_fold: {cloth.piterations: 5}
  object_cover: {cloth.piterations: 5}
artefacts:
  - name: experts
    title: "Experts, 5 cloth solver iterations"
    tasks: [cloth_fold, object_cover]
    methods: []
    setups: [original, rot, scale, rot_scale]
