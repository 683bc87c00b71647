# H70: H69 put Cloth Folding's fall under Scale and Rot+Scale on six seeds (H68b: 0.88 / 0.86 against
# 1.00) on the pre-trained encoder: heads of seeds 0, 3 and 5 score 0.85-0.98 under Scale on seed 0's
# encoder and 0.60-0.82 on seed 3's. If a weak encoder is an undertrained one, twice the shipped quick
# pre-training (5,000 steps of 16 pairs instead of 2,500, H46's budget, about twice the cost) narrows the
# spread over seeds and lifts both setups to within 0.1 of Original on the same six seeds. The shipped
# `equivact` beside it is H68b's cells (run with --results pointing at H68b's results root):
#   equivbench compare results/h70-cloth-twice-the-steps-six-seeds results/h70-cloth-twice-the-steps-six-seeds \
#     --match equivact=equivact_steps2x
study: h70-cloth-twice-the-steps-six-seeds
title: "H70: Cloth Folding with twice the quick pre-training steps, six seeds"
profile: quick
backend: bullet
seeds: [0, 1, 2, 3, 4, 5]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 50
  pretrain: 200
variants:
  equivact_steps2x:
    base: equivact
    label: "EquivAct, 5,000 pre-training steps of 16 pairs"
    color: "#8c564b"
    recipe_params: {pretrain.steps: 5000, pretrain.batch: 16}
artefacts:
  - name: h70
    title: "H70: EquivAct on Cloth Folding, the shipped pre-training and twice its steps, six seeds"
    tasks: [cloth_fold]
    methods: [equivact, equivact_steps2x]
    setups: [original, rot, scale, rot_scale]
