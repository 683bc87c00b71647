# H27c: H27 on Cloth Folding (seeds 0, 1, 2), the task H27 did not run: the paper's head widths on the
# shipped quick frozen encoders. Same data, encoders' recipe and budget as the quick study.
study: h27c-wider-heads-cloth
title: "H27c: Cloth Folding, heads at the quick and the paper's widths"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 40
variants:
  equivact_wide_heads:
    base: equivact
    label: "EquivAct, heads 64 / 32 wide"
    color: "#8c564b"
    params: {head.velocity_hidden: 64, head.gripper_hidden: 32}
artefacts:
  - name: h27c
    title: "H27c: Cloth Folding heads at both widths"
    tasks: [cloth_fold]
    methods: [equivact, equivact_wide_heads]
    setups: [original, rot, scale, rot_scale]
