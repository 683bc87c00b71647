study: syntax
profile: smoke
seeds: [0, 1
episodes: 1
