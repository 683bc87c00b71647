study: typ(es
profile: smoke
backend: bullet
methods_file: ../
