# H55: every physics failure of EquivAct in H53 (five Object Covering episodes at 10,000 steps) and H54 (two
# large cloths) came after the task was done (reward 0.99 the step before): a gripper lowered to its 1 cm
# height clamp pressed the node it held, grasped 1.5 cm below its centre, into the floor, and the cloth blew
# up. Bullet 1.2.0 (ODE 1.2.0, Simbody 1.1.0) keeps a held node on the floor (docs/design/physics.md 4). If
# those failures were the whole of H53's Scale and Rot+Scale loss, H53's recipe on the mended physics holds
# every setup within 0.1 of Original. H53's two recipes again, both pinned (`equivact` itself runs 10,000 steps
# on Object Covering since H55), study seed 0, seeds 0-2, ten episodes, paired:
#   equivbench compare results/h55-cover-held-node-on-the-floor results/h55-cover-held-node-on-the-floor --match equivact_steps1x=equivact_steps2x
study: h55-cover-held-node-on-the-floor
title: "H55: Object Covering at both budgets with a held node kept on the floor"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
variants:
  equivact_steps1x:
    base: equivact
    label: "EquivAct, 5,000 pre-training steps of 8 pairs"
    color: "#d62728"
    recipe_params: {pretrain.steps: 5000, pretrain.batch: 8}
  equivact_steps2x:
    base: equivact
    label: "EquivAct, 10,000 pre-training steps of 8 pairs"
    color: "#17becf"
    recipe_params: {pretrain.steps: 10000, pretrain.batch: 8}
artefacts:
  - name: h55
    title: "H55: EquivAct on Object Covering, both budgets, a held node kept on the floor"
    tasks: [object_cover]
    methods: [equivact_steps1x, equivact_steps2x]
    setups: [original, rot, scale, rot_scale]
