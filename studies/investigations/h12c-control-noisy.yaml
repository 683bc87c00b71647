# H12's control: is it the noise or the draw? H12 changed the demonstrations' noise and, with it, which
# demonstrations the heads saw. The same comparison on another draw (study seed 1: other demonstrations,
# other pre-training data, other evaluation scenes outside Original) at demo noise 0.06; its twin is
# h12b-control-shipped-noise.yaml. If the failing seeds come back at 0.02 and not at 0.06, the noise is
# what helps; if both draws behave alike, H12's gain was the draw.
study: h12c-control-noisy
title: "H12 control: study seed 1, demo noise 0.06"
profile: quick
backend: bullet
seed: 1
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
  demo_noise: 0.06
artefacts:
  - name: h12_control
    title: "H12 control (study seed 1, demo noise 0.06)"
    tasks: [cloth_fold]
    methods: [equivact]
    setups: [original, rot_view]
