# H18b: H18's centroid noise was calibrated on a wrong measurement (two views of *different* scenes; see
# the investigations README). `equivbench views` measures the real shift between two views of one Box
# Closing state at 0.10 mean radii on average (up to 0.19; 0.08 in Object Covering), about 0.06 per axis,
# where H18 drew 0.2 per axis. The same experiment at the measured size (EFEM's 0.05 is close to it).
study: h18b-center-noise-calibrated
title: "H18b: centroid noise of the measured size"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
  tasks:
    box_close: {pretrain: 2000}
variants:
  equivact_center_noise_006:
    base: equivact
    label: "EquivAct, centroid noise 0.06 in pre-training"
    color: "#9edae5"
    recipe_params: {encoder.center_noise_std: 0.06}
artefacts:
  - name: h18b
    title: "H18b: centroid noise of the measured size"
    tasks: [object_cover, box_close]
    methods: [equivact, equivact_center_noise_006]
    setups: [original, rot, rot_view]
