# H27: heads of the paper's width on the quick encoder. The quick profile trains velocity and gripper
# branches of 32 and 16 channels (the paper profile: 64 and 32); H9 gave the heads more steps, never more
# width. If the frozen features hold what Rot and Scale need and the narrow heads cannot read it out, the
# paper's widths raise Object Covering and Box Closing where the frozen recipe falls short. The encoders
# are the shipped quick ones (the same pre-training cells as H23's frozen rows).
study: h27-wider-heads
title: "H27: velocity and gripper heads at the paper's widths on the quick encoder"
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
  equivact_wide_heads:
    base: equivact
    label: "EquivAct, heads 64 / 32 wide"
    color: "#8c564b"
    params: {head.velocity_hidden: 64, head.gripper_hidden: 32}
artefacts:
  - name: h27
    title: "H27: heads at the quick (32 / 16) and the paper's (64 / 32) widths"
    tasks: [object_cover, box_close]
    methods: [equivact, equivact_wide_heads]
    setups: [original, rot, scale, rot_scale]
