# H67: Box Closing on the paper's 50 demonstrations. The quick profile records 20 demonstrations; the
# paper records 50 noisy ones of the one canonical scene (section V, "Demonstration data"), with one
# camera. H66 found that four recording cameras (80 clouds of 20 demonstrations) close the far-view gap of
# Box Closing (1.00 / 1.00 / 0.97 / 0.92 against 1.00 / 0.88 / 0.98 / 0.83). If what the heads lacked is
# demonstration data rather than views, the paper's 50 one-camera demonstrations lift Rot and Rot+Scale to
# within 0.1 of Original, inside the paper's protocol. The sibling h67b-box-eighty-demos.yaml holds the
# cloud count at H66's 80 with one camera, which separates the views from the quantity. The control is
# H66's one-camera study (the same pre-trained encoders, the same evaluation scenes):
#   equivbench compare results/h66-box-one-camera results/h67-box-fifty-demos
study: h67-box-fifty-demos
title: "H67: Box Closing on the paper's 50 demonstrations"
profile: quick
backend: bullet
seeds: [0, 1, 2]
episodes: 10
oracle: false
methods_file: ../../policies/methods.yaml
data:
  demos: 50
  pretrain: 200
  tasks:
    box_close: {pretrain: 2000}
artefacts:
  - name: h67
    title: "H67: Box Closing, 50 demonstrations from one camera"
    tasks: [box_close]
    methods: [equivact, equivact_no_pretrain]
    setups: [original, rot, scale, rot_scale]
