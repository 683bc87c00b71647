# The runner's end-to-end fixture: the example kNN-BC plugin and the faulty fixture policy on the
# fixture reach task and the fixture backend. Every stage runs; nothing needs physics or LibTorch.
study: fixture
title: "Fixture study (test plugins only)"
profile: smoke
backend: fixture_points
methods_file: ../methods.yaml
seeds: [0, 1]
episodes: 3
data: {demos: 3, pretrain: 4}
tasks_config:
  fixture_reach: {horizon: 12}
artefacts:
  - name: fig_fixture
    title: "Fixture: reach"
    tasks: [fixture_reach]
    methods: [knn, faulty_ok]
    setups: [original, rot, scale]
    paper:
      knn: {fixture_reach: {original: 0.9}}
