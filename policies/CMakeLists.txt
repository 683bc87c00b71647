# Policy plugins. All networks live once in policies/nn (LibTorch), linked statically into each
# plugin; no LibTorch type crosses the plugin ABI.
if(EQUIVBENCH_WITH_TORCH)
  add_library(equivbench_nn STATIC nn/vn.cc nn/vn_fused.cc nn/train.cc nn/pointnet.cc)
  target_include_directories(equivbench_nn PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/nn)
  target_link_libraries(equivbench_nn PUBLIC equivbench_sdk equivbench_dataset nlohmann_json::nlohmann_json ${TORCH_LIBRARIES})
  target_compile_options(equivbench_nn PUBLIC ${TORCH_CXX_FLAGS})
  set_target_properties(equivbench_nn PROPERTIES POSITION_INDEPENDENT_CODE ON)

  foreach(plugin equivact pointnet_bc pointcontrast_bc)
    equivbench_add_plugin(${plugin} KIND policy SOURCES ${plugin}/${plugin}.cc)
    target_link_libraries(${plugin} PRIVATE equivbench_nn)
  endforeach()
endif()
