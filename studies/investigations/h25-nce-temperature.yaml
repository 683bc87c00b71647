# H25: the temperature of PointInfoNCE. Every study so far pre-trained at the paper's tau = 0.07
# (networks.md asks for a sweep over {0.07, 0.1, 0.2, 0.4}). A sharper temperature weights the hardest
# negatives, which on a partial cloud are the nearby points of the same surface; a softer one spreads the
# gradient over the whole cloud, which may be what the frozen features need to see past a change of view.
# Object Covering first: the task whose Rot and Scale the frozen pre-trained features carry (H23). The
# tau = 0.07 rows are H23's frozen cells (the same keys, from the cache).
study: h25-nce-temperature
title: "H25: the PointInfoNCE temperature, frozen EquivAct on Object Covering"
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
  equivact_tau01:
    base: equivact
    label: "EquivAct, tau 0.1"
    color: "#8c564b"
    recipe_params: {nce.tau: 0.1}
  equivact_tau02:
    base: equivact
    label: "EquivAct, tau 0.2"
    color: "#e377c2"
    recipe_params: {nce.tau: 0.2}
  equivact_tau04:
    base: equivact
    label: "EquivAct, tau 0.4"
    color: "#7f7f7f"
    recipe_params: {nce.tau: 0.4}
artefacts:
  - name: h25
    title: "H25: frozen EquivAct pre-trained at four temperatures"
    tasks: [object_cover]
    methods: [equivact, equivact_tau01, equivact_tau02, equivact_tau04]
    setups: [original, rot, scale, rot_scale]
