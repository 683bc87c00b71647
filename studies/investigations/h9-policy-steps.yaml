# Policy capacity: open loop the shipped recipe still has 0.6-0.7 relative velocity error on its own
# training frames (`equivbench fit`), and its Box Closing rollouts leave the demonstrated states within a
# few steps. The same recipe (equivact of policies/methods.yaml, written out) with three times the policy steps
# (3,000 of 16 frames; the frozen encoder's features are cached, so a step is cheap). Compare with
# equivact's rows in H2 (cloth tasks) and H5 (Box Closing), which are the same recipe and data.
study: h9-policy-steps
title: "H9: more policy steps for the frozen heads"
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
  equivact_steps3k:
    base: equivact_text
    label: "EquivAct, 3,000 policy steps"
    color: "#393b79"
    recipe_params: {decoder.local_features: true}
    params: {head.velocity_input: local_eef, head.velocity_global: true, policy.steps: 3000}
artefacts:
  - name: h9
    title: "H9: 3,000 policy steps"
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact_steps3k]
    setups: [original, rot, scale, rot_scale]
