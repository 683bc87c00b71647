# Google Benchmark binaries (not tests: speed is measured, never asserted). docs/ holds the figures.
find_package(benchmark REQUIRED)
add_executable(equivbench_bench task_bench.cc)
target_link_libraries(equivbench_bench PRIVATE equivbench_core benchmark::benchmark)
if(EQUIVBENCH_WITH_TORCH)
  add_executable(equivbench_nn_bench nn_bench.cc)
  target_link_libraries(equivbench_nn_bench PRIVATE equivbench_nn benchmark::benchmark)
  target_include_directories(equivbench_nn_bench PRIVATE ${PROJECT_SOURCE_DIR}/harness)
endif()
