# The example plugin builds the same way inside this tree and outside it:
#   cmake -S plugins/example -B build-example -DCMAKE_PREFIX_PATH=<equivbench install prefix>
#   cmake --build build-example
#   EQUIVBENCH_PLUGIN_PATH=$PWD/build-example equivbench plugins
cmake_minimum_required(VERSION 3.25)
if(NOT TARGET equivbench_sdk)
  project(equivbench_example_plugin LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  find_package(EquivBench REQUIRED)
  set(example_output_dir ${CMAKE_CURRENT_BINARY_DIR})
endif()

equivbench_add_plugin(knn_bc KIND policy SOURCES knn_bc.cc OUTPUT_DIR ${example_output_dir})
if(TARGET EquivBench::dataset)
  target_link_libraries(knn_bc PRIVATE EquivBench::dataset)
else()
  target_link_libraries(knn_bc PRIVATE equivbench_dataset)
endif()
