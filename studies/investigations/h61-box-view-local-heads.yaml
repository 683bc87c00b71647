# H61: Box Closing's remaining gap (1.00 / 0.88 / 0.98 / 0.83 over three seeds, H56-H58) is the far view: the
# failures are the same scenes on every seed (Rot+Scale episodes 3, 5 and 7 fail on three to five seeds of
# five), those where the fixed camera sees the lid lying open in front of the box (yaws of about 180-315
# degrees), and open loop (`equivbench fit` on demonstrations recorded in the evaluation scenes) the velocity
# cosine falls from about 0.8 there to about 0.5. The shipped velocity branch reads two channels computed from
# the whole visible cloud, the global feature Theta_R (`head.velocity_global`) and the end-effector's position
# in the cloud's normalised frame (`head.eef_position`); a far view changes both however local the geometry
# at the gripper is. If they carry the view into the velocity, heads without them hold the far view better.
# The shipped encoders (H58's, cached), new heads; study seed 0, seeds 0-2, ten episodes, paired:
#   equivbench compare results/h61-box-view-local-heads results/h61-box-view-local-heads --match equivact=equivact_no_global
study: h61-box-view-local-heads
title: "H61: Box Closing with velocity heads that read no whole-cloud channel"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
  tasks:
    box_close: {pretrain: 2000}
variants:
  equivact_no_global:
    base: equivact
    label: "EquivAct, velocity head without Theta_R"
    color: "#17becf"
    params: {head.velocity_global: false}
  equivact_offsets_only:
    base: equivact
    label: "EquivAct, velocity head on local features and offsets only"
    color: "#8c564b"
    params: {head.velocity_global: false, head.eef_position: false}
artefacts:
  - name: h61
    title: "H61: EquivAct on Box Closing, velocity heads with and without the whole-cloud channels"
    tasks: [box_close]
    methods: [equivact, equivact_no_global, equivact_offsets_only]
    setups: [original, rot, scale, rot_scale]
