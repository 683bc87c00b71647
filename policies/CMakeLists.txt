# Policy plugins. All networks live once in policies/nn (LibTorch), linked statically into each
# plugin; no LibTorch type crosses the plugin ABI.
if(EQUIVBENCH_WITH_TORCH)
  add_library(equivbench_nn STATIC nn/vn.cc nn/vn_fused.cc nn/train.cc nn/pointnet.cc nn/sparse_conv.cc nn/minkunet.cc nn/equivact_net.cc)
  target_include_directories(equivbench_nn PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/nn)
  target_link_libraries(equivbench_nn PUBLIC equivbench_sdk equivbench_dataset nlohmann_json::nlohmann_json ${TORCH_LIBRARIES})
  target_compile_options(equivbench_nn PUBLIC ${TORCH_CXX_FLAGS})
  set_target_properties(equivbench_nn PROPERTIES POSITION_INDEPENDENT_CODE ON)
  # Without errno from sqrt and without trapping floating point (neither changes a value: sqrt stays
  # correctly rounded, nothing is reassociated) GCC vectorises the fused kernels' branch-free loops.
  set_source_files_properties(nn/vn_fused.cc PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
  # nearest_point's loop must round as LibTorch's formula does, so no multiply-add is fused there
  # (it would be on a target with FMA, such as -march=native)
  set_source_files_properties(nn/vn.cc PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")

  foreach(plugin equivact pointnet_bc pointcontrast_bc)
    equivbench_add_plugin(${plugin} KIND policy SOURCES ${plugin}/${plugin}.cc)
    target_link_libraries(${plugin} PRIVATE equivbench_nn)
  endforeach()
  # LibTorch 1.13's headers do not compile as C++20 under clang (std::vector<c10::IValue> of an incomplete
  # type in ATen/core/List.h); the torch code is C++17-clean, so clang builds (the fuzz preset) use that
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    set_target_properties(equivbench_nn equivact pointnet_bc pointcontrast_bc PROPERTIES CXX_STANDARD 17)
  endif()
endif()
