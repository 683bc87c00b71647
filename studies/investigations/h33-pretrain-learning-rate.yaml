# H33: is the quick pre-training held back by its learning rate? At the quick budget (300 steps of 8 pairs
# at 1e-3, warm-up and cosine decay) the held-out correspondence accuracy ends at 0.07-0.17 with the loss
# still falling, and the frozen policy scores as it does on a random encoder (H32). Ten times the steps
# on the paper's 200 episodes reach 0.28-0.40 and lift every task (H28, H29), but do not fit the quick
# profile. If the 300 steps are optimisation-limited, a larger learning rate reaches part of that
# accuracy at the same cost. Run as a screen of the pre-training stage only (the held-out accuracy of
# three and ten times the rate, and of 1,000 steps at the shipped rate for scale):
#   equivbench run studies/investigations/h33-pretrain-learning-rate.yaml --stage pretrain -j2
# The whole study (policies on those encoders; seeds 0-2, ten episodes, the `equivact` cells H32's) was
# not run: the screen stayed far below the accuracy at which pre-training moved a policy (H28, H29).
study: h33-pretrain-learning-rate
title: "H33: the quick pre-training at three and ten times its learning rate"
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
  equivact_pretrain_lr3e3:
    base: equivact
    label: "EquivAct, pre-trained at 3e-3"
    color: "#2ca02c"
    recipe_params: {pretrain.lr: 0.003}
  equivact_pretrain_lr1e2:
    base: equivact
    label: "EquivAct, pre-trained at 1e-2"
    color: "#d62728"
    recipe_params: {pretrain.lr: 0.01}
  equivact_pretrain_1000:
    base: equivact
    label: "EquivAct, 1,000 pre-training steps"
    color: "#9467bd"
    recipe_params: {pretrain.steps: 1000}
artefacts:
  - name: h33
    title: "H33: pre-training learning rate"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact, equivact_pretrain_lr3e3, equivact_pretrain_lr1e2, equivact_pretrain_1000]
    setups: [original, rot, scale, rot_scale]
