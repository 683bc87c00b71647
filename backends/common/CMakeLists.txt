# What the backends share (backend_kit.h): linked into each backend plugin.
add_library(equivbench_backend_kit STATIC backend_kit.cc)
target_include_directories(equivbench_backend_kit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(equivbench_backend_kit PUBLIC equivbench_sdk)
set_target_properties(equivbench_backend_kit PROPERTIES POSITION_INDEPENDENT_CODE ON)
