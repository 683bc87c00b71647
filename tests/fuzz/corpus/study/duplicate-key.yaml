study: dup
profile: smoke
profile: quick
