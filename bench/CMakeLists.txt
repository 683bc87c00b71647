# Google Benchmark binaries (not tests: speed is measured, never asserted). docs/ holds the figures.
find_package(benchmark REQUIRED)
add_executable(equivbench_bench task_bench.cc)
target_link_libraries(equivbench_bench PRIVATE equivbench_core benchmark::benchmark)
