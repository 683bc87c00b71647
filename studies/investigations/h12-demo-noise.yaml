# Do the failing closed loops come from demonstrations that never leave the expert's path? One training
# seed in three fails Cloth Folding in every setup although it fits its demonstrations open loop as
# well as a good seed (H10), and Box Closing rollouts leave the demonstrated states within a few steps
# (H9). DART (Laskey et al. 2017) widens the demonstrated states by executing the expert with more
# noise while recording its clean actions. Here: three times the shipped execution noise (0.06 m/s
# scale instead of 0.02), everything else as shipped; compare with H10's EquivAct rows (same seeds,
# same setups, same pre-trained encoders: the pre-training data and cells are unchanged).
study: h12-demo-noise
title: "H12: demonstrations with three times the execution noise (DART-style)"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
  demo_noise: 0.06
  tasks:
    box_close: {pretrain: 2000}
artefacts:
  - name: h12
    title: "H12: EquivAct trained on noisier demonstrations"
    tasks: [cloth_fold, box_close]
    methods: [equivact]
    setups: [original, rot_view]
