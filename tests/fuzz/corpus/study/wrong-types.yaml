study: types
profile: smoke
backend: bullet
methods_file: ../../methods.yaml
seeds: zero
episodes: [1]
artefacts: {}
