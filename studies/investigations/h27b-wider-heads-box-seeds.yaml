# H27b: H27 on three more training seeds (3, 4, 5) of Box Closing, where the paper's head widths lifted
# every setup without a difference beyond noise at three seeds. Same data, encoders' recipe and budget.
study: h27b-wider-heads-box-seeds
title: "H27b: Box Closing, heads at the quick and the paper's widths, three more seeds"
profile: quick
backend: bullet
seeds: [3, 4, 5]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
  tasks:
    box_close: {pretrain: 2000}
variants:
  equivact_wide_heads:
    base: equivact
    label: "EquivAct, heads 64 / 32 wide"
    color: "#8c564b"
    params: {head.velocity_hidden: 64, head.gripper_hidden: 32}
artefacts:
  - name: h27b
    title: "H27b: Box Closing heads at both widths, seeds 3-5"
    tasks: [box_close]
    methods: [equivact, equivact_wide_heads]
    setups: [original, rot, scale, rot_scale]
