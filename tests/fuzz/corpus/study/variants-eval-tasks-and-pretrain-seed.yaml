# Study variants with eval_tasks_config and pretrain_seed (H38 and H39), one of them bad in both.
study: variants-eval-tasks-and-pretrain-seed
profile: quick
backend: bullet
seed: 1
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 20
  pretrain: 200
tasks_config:
  object_cover: {cloth.piterations: 10}
variants:
  equivact_data10:
    base: equivact
    label: "EquivAct, data at 10 cloth solver iterations"
    pretrain_seed: 2
    eval_tasks_config:
      object_cover: {cloth.piterations: 5}
  bad_seed:
    base: equivact
    pretrain_seed: -3
    eval_tasks_config: {object_cover: [1, 2], no_task: {}}
artefacts:
  - name: h38
    tasks: [object_cover]
    methods: [equivact_data10, bad_seed]
    setups: [original, rot]
