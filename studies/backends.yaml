# The same tasks on every engine, side by side: the experts (oracle rows) and EquivAct, reward per
# setup and wall time per episode per engine.
study: backends
title: "Cross-engine study: Bullet, ODE and Simbody under the same tasks"
profile: quick
backend: bullet
episodes: {smoke: 1, quick: 5, paper: 20}
data:
  # 20 at quick, as when its reference (results/reference/backends/) was made; the quick study records 50
  demos: {smoke: 2, quick: 20, paper: 50}
  pretrain: {smoke: 4, quick: 200, paper: 200}
  tasks:
    box_close: {pretrain: {smoke: 8, quick: 2000, paper: 20000}}
artefacts:
  - name: bullet
    title: "Bullet 3.24"
    backend: bullet
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
  - name: ode
    title: "ODE 0.16.2"
    backend: ode
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
  - name: simbody
    title: "Simbody 3.7"
    backend: simbody
    tasks: [cloth_fold, object_cover, box_close]
    methods: [equivact]
    setups: [original, rot, scale, rot_scale]
