# H67b: H67's control for quantity. H66's four cameras gave the heads 80 clouds of 20 demonstrations;
# here 80 demonstrations from the one camera give them as many clouds (and four times the states) without
# another view. If this closes Box Closing's far-view gap as H66 did, H66 measured quantity; if it does not,
# the views. See h67-box-fifty-demos.yaml.
#   equivbench compare results/h66-box-one-camera results/h67b-box-eighty-demos
#   equivbench compare results/h67b-box-eighty-demos results/h66-box-demo-views
study: h67b-box-eighty-demos
title: "H67b: Box Closing on 80 demonstrations from one camera"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 80
  pretrain: 200
  tasks:
    box_close: {pretrain: 2000}
artefacts:
  - name: h67b
    title: "H67b: Box Closing, 80 demonstrations from one camera"
    tasks: [box_close]
    methods: [equivact, equivact_no_pretrain]
    setups: [original, rot, scale, rot_scale]
