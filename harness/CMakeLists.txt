# The harness: study files, planning, runner, results store, reports, and the equivbench command.
find_package(PNG REQUIRED)
add_library(equivbench_core STATIC
  atomic_file.cc
  cache_entry.cc
  cell_spec.cc
  cell_exec.cc
  cell_process.cc
  cluster.cc
  compare.cc
  datagen.cc
  episode.cc
  fit.cc
  mesh_stretch.cc
  picture.cc
  plan.cc
  progress_display.cc
  eta.cc
  estimate.cc
  report.cc
  report_claims.cc
  report_data.cc
  report_export.cc
  report_parts.cc
  machine_share.cc
  results_layout.cc
  run_context.cc
  runner.cc
  shell.cc
  stats.cc
  store.cc
  strata.cc
  study.cc
  study_artefacts.cc
  study_methods.cc
  study_reader.cc
  yaml_file.cc)
target_include_directories(equivbench_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)  # the digests of cache entries
target_link_libraries(equivbench_core PUBLIC
  equivbench_sdk equivbench_loader equivbench_dataset equivbench_taskkit
  yaml-cpp nlohmann_json::nlohmann_json fmt::fmt SQLite::SQLite3 PNG::PNG PkgConfig::HDF5_SERIAL PkgConfig::XXHASH Threads::Threads)
target_compile_definitions(equivbench_core PRIVATE
  EQUIVBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  EQUIVBENCH_VERSION="${PROJECT_VERSION}")

if(EQUIVBENCH_WITH_VIDEO)  # rollout videos: VP9 in WebM
  pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)
  target_sources(equivbench_core PRIVATE video.cc)
  target_link_libraries(equivbench_core PUBLIC PkgConfig::FFMPEG)
  target_compile_definitions(equivbench_core PUBLIC EQUIVBENCH_WITH_VIDEO=1)
endif()

if(EQUIVBENCH_WITH_REMOTE)  # `equivbench robot-server`
  target_sources(equivbench_core PRIVATE robot_server.cc)
  target_link_libraries(equivbench_core PUBLIC equivbench_robot_protocol)
  target_compile_definitions(equivbench_core PUBLIC EQUIVBENCH_WITH_REMOTE=1)
endif()

add_executable(equivbench main.cc cli.cc cli_study.cc cli_tools.cc cli_episode_tools.cc)
if(EQUIVBENCH_WITH_REMOTE)
  target_sources(equivbench PRIVATE cli_robot.cc)
endif()
target_link_libraries(equivbench PRIVATE equivbench_core CLI11::CLI11)
set_target_properties(equivbench PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS equivbench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
