# The shared camera and scene kit, then one plugin per task.
find_package(PCL 1.13 REQUIRED COMPONENTS common filters surface io)

add_library(equivbench_taskkit STATIC common/camera.cc common/cloud_file.cc common/farthest_point.cc common/scene_kit.cc
            common/cloth_common.cc)
# no value changes (finite, non-negative distances), and the loop vectorises: common/farthest_point.cc
set_source_files_properties(common/farthest_point.cc PROPERTIES COMPILE_OPTIONS
  "-ffinite-math-only;-fno-signed-zeros;-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
target_include_directories(equivbench_taskkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_include_directories(equivbench_taskkit SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(equivbench_taskkit PUBLIC equivbench_sdk PRIVATE ${PCL_LIBRARIES})
set_target_properties(equivbench_taskkit PROPERTIES POSITION_INDEPENDENT_CODE ON)

foreach(task cloth_fold object_cover box_close)
  equivbench_add_plugin(${task} KIND task SOURCES ${task}/${task}.cc)
  target_link_libraries(${task} PRIVATE equivbench_taskkit)
endforeach()
target_include_directories(object_cover SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(object_cover PRIVATE ${PCL_LIBRARIES})
