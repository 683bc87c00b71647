# GoogleTest suites mirroring the source folders, the test-only fixture plugins, and the
# out-of-tree plugin check. Fixture plugins live in their own directories so that a normal
# `equivbench plugins` never lists them.
find_package(GTest REQUIRED)
include(GoogleTest)

set(FIXTURE_PLUGIN_DIR ${CMAKE_BINARY_DIR}/tests/plugins)
set(BAD_PLUGIN_DIR ${CMAKE_BINARY_DIR}/tests/bad_plugins)

equivbench_add_plugin(fixture_points KIND backend SOURCES fixtures/plugins/fixture_points_backend.cc OUTPUT_DIR ${FIXTURE_PLUGIN_DIR})
equivbench_add_plugin(fixture_reach KIND task SOURCES fixtures/plugins/fixture_reach_task.cc OUTPUT_DIR ${FIXTURE_PLUGIN_DIR})
equivbench_add_plugin(fixture_needs_cloth KIND task SOURCES fixtures/plugins/fixture_reach_task.cc OUTPUT_DIR ${FIXTURE_PLUGIN_DIR})
target_compile_definitions(fixture_needs_cloth PRIVATE FIXTURE_TASK_NAME="fixture_needs_cloth" FIXTURE_NEEDS_CLOTH)
equivbench_add_plugin(fixture_faulty KIND policy SOURCES fixtures/plugins/fixture_faulty_policy.cc OUTPUT_DIR ${FIXTURE_PLUGIN_DIR})

foreach(kind 1 2 3)
  add_library(bad_plugin_${kind} MODULE fixtures/plugins/bad_plugins.cc)
  target_link_libraries(bad_plugin_${kind} PRIVATE equivbench_sdk)
  target_compile_definitions(bad_plugin_${kind} PRIVATE BAD_KIND=${kind})
  set_target_properties(bad_plugin_${kind} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${BAD_PLUGIN_DIR})
endforeach()
set_target_properties(bad_plugin_1 PROPERTIES OUTPUT_NAME old_abi)
set_target_properties(bad_plugin_2 PROPERTIES OUTPUT_NAME not_a_plugin)
set_target_properties(bad_plugin_3 PROPERTIES OUTPUT_NAME unresolved_symbol)

# The suites that need no engine and no network run in every configuration (the `minimal` preset
# included); the task, engine and policy suites need Bullet (and the policy suites LibTorch).
set(core_tests
  plugins/loader_test.cc
  plugins/dataset_test.cc
  plugins/random_test.cc
  harness/cell_spec_test.cc
  harness/study_test.cc
  harness/store_report_test.cc
  harness/stats_test.cc
  harness/eta_test.cc
  harness/picture_test.cc
  harness/episode_test.cc
  harness/mesh_stretch_test.cc
  harness/runner_test.cc
  harness/machine_share_test.cc
  backends/backend_kit_test.cc)
if(EQUIVBENCH_WITH_BULLET)
  list(APPEND core_tests tasks/camera_test.cc tasks/tasks_test.cc backends/engine_test.cc)
endif()
if(EQUIVBENCH_WITH_BULLET AND EQUIVBENCH_WITH_REMOTE)
  list(APPEND core_tests backends/remote_test.cc)
endif()
if(EQUIVBENCH_WITH_BULLET AND EQUIVBENCH_WITH_TORCH)
  list(APPEND core_tests policies/equivact_test.cc policies/baselines_test.cc)
endif()
add_executable(equivbench_tests ${core_tests})
target_link_libraries(equivbench_tests PRIVATE equivbench_core equivbench_backend_kit GTest::gtest_main)
target_include_directories(equivbench_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # main_registry.h
add_dependencies(equivbench_tests equivbench fixture_points fixture_reach fixture_needs_cloth fixture_faulty
  bad_plugin_1 bad_plugin_2 bad_plugin_3 knn_bc cloth_fold object_cover box_close)
foreach(engine bullet ode simbody)
  string(TOUPPER ${engine} option)
  if(EQUIVBENCH_WITH_${option})
    add_dependencies(equivbench_tests ${engine})
  endif()
endforeach()
if(EQUIVBENCH_WITH_REMOTE)
  add_dependencies(equivbench_tests remote)
endif()
if(EQUIVBENCH_WITH_TORCH)
  add_dependencies(equivbench_tests equivact pointnet_bc pointcontrast_bc)
endif()
target_compile_definitions(equivbench_tests PRIVATE
  FIXTURE_PLUGIN_DIR="${FIXTURE_PLUGIN_DIR}"
  BAD_PLUGIN_DIR="${BAD_PLUGIN_DIR}"
  MAIN_PLUGIN_DIR="${EQUIVBENCH_PLUGIN_OUTPUT_DIR}"
  FIXTURE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  EQUIVBENCH_EXE="$<TARGET_FILE:equivbench>"
  PROJECT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PROTO_DIR="${PROJECT_SOURCE_DIR}/backends/remote/proto")
gtest_discover_tests(equivbench_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# An out-of-tree plugin: install the SDK into a prefix, build plugins/example against it with
# find_package(EquivBench), and load it through EQUIVBENCH_PLUGIN_PATH.
add_test(NAME sdk.out_of_tree_plugin
  COMMAND ${CMAKE_COMMAND} -E env bash ${CMAKE_CURRENT_SOURCE_DIR}/sdk/out_of_tree_plugin.sh
          ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}/plugins/example)
set_tests_properties(sdk.out_of_tree_plugin PROPERTIES TIMEOUT 600)

# the networks' own tests need LibTorch: a separate binary keeps the main suite quick to build
if(EQUIVBENCH_WITH_TORCH)
  add_executable(equivbench_nn_tests policies/nn/vn_test.cc policies/nn/vn_fused_test.cc policies/nn/checkpoint_test.cc
                 policies/nn/trainer_test.cc policies/nn/sparse_conv_test.cc
                 policies/nn/minkunet_test.cc)
  target_link_libraries(equivbench_nn_tests PRIVATE equivbench_nn GTest::gtest_main)
  gtest_discover_tests(equivbench_nn_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# The smoke profile of every shipped study, end to end (issue: the paper's comparisons)
if(EQUIVBENCH_WITH_TORCH AND EQUIVBENCH_WITH_BULLET)
  add_test(NAME studies.smoke_end_to_end
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/studies/smoke_study.sh $<TARGET_FILE:equivbench> ${PROJECT_SOURCE_DIR}/studies
            ${CMAKE_BINARY_DIR}/test-artefacts/smoke-report)
  set_tests_properties(studies.smoke_end_to_end PROPERTIES TIMEOUT 1200 FIXTURES_SETUP smoke_report)
  # the smoke report as a user sees it, in Debian's Chromium; the screenshot stays in test-artefacts/
  add_test(NAME report.html_in_chromium
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/check_report.sh ${CMAKE_BINARY_DIR}/test-artefacts/smoke-report)
  set_tests_properties(report.html_in_chromium PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED smoke_report)
  if(EQUIVBENCH_WITH_REMOTE)  # Table I through the robot protocol equals Table I on Bullet
    add_test(NAME studies.hardware_smoke
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/studies/hardware_study.sh $<TARGET_FILE:equivbench> ${PROJECT_SOURCE_DIR}/studies)
    set_tests_properties(studies.hardware_smoke PROPERTIES TIMEOUT 1200)
    add_test(NAME studies.recorded_demos
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/studies/record_study.sh $<TARGET_FILE:equivbench> ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)
    set_tests_properties(studies.recorded_demos PROPERTIES TIMEOUT 600)
  endif()
endif()

# The Slurm path on a real single-node Slurm from Debian (scripts/slurm-single-node.sh): one job
# array per stage, then merge; the merged results equal an uninterrupted run's.
add_test(NAME cluster.slurm_single_node
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cluster/slurm_single_node.sh $<TARGET_FILE:equivbench>
          ${CMAKE_CURRENT_SOURCE_DIR}/fixtures ${FIXTURE_PLUGIN_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(cluster.slurm_single_node PROPERTIES TIMEOUT 1200)

# The per-episode export reads back in Python to the store, and `compare` passes on two identical runs
# and flags the cells a changed task parameter moved (the fixture plugins: no engine needed).
add_test(NAME report.export_and_compare
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report/compare_and_export.sh $<TARGET_FILE:equivbench>
          ${CMAKE_CURRENT_SOURCE_DIR}/fixtures ${FIXTURE_PLUGIN_DIR})
set_tests_properties(report.export_and_compare PROPERTIES TIMEOUT 300)

# Two runs at once on one results root share the work through the cells' locks and fail nothing.
add_test(NAME runner.two_runs_at_once_on_one_results_root
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/runner/concurrent_runs.sh $<TARGET_FILE:equivbench>
          ${CMAKE_CURRENT_SOURCE_DIR}/fixtures ${FIXTURE_PLUGIN_DIR})
set_tests_properties(runner.two_runs_at_once_on_one_results_root PROPERTIES TIMEOUT 300)

# A damaged cache entry (truncated, a flipped byte, replaced by hand) is found, set aside and recomputed.
add_test(NAME runner.damaged_cache_entries_are_recomputed
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/runner/damaged_cache.sh $<TARGET_FILE:equivbench>
          ${CMAKE_CURRENT_SOURCE_DIR}/fixtures ${FIXTURE_PLUGIN_DIR})
set_tests_properties(runner.damaged_cache_entries_are_recomputed PROPERTIES TIMEOUT 300)

# A cell killed by SIGTERM from outside the runner (Slurm's preemption and requeue signal every process of
# the job) is stopped, not recorded failed, and the same command completes to an uninterrupted run's results.
add_test(NAME runner.cell_stopped_from_outside_is_not_failed
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/runner/cell_stopped_from_outside.sh $<TARGET_FILE:equivbench>
          ${CMAKE_CURRENT_SOURCE_DIR}/fixtures ${FIXTURE_PLUGIN_DIR})
set_tests_properties(runner.cell_stopped_from_outside_is_not_failed PROPERTIES TIMEOUT 300)

# Hostile study files (syntax errors, deep nesting, an alias bomb, huge numbers, wrong types, unknown
# names, non-UTF-8 bytes, a 100 MB file) are refused by `plan` with the file and line: no signal, no hang.
add_test(NAME studies.hostile_inputs_are_refused
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/studies/hostile_inputs.sh $<TARGET_FILE:equivbench>
          ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/hostile)
set_tests_properties(studies.hostile_inputs_are_refused PROPERTIES TIMEOUT 300)

# A full disk (a small tmpfs the test mounts) stops the run, records no cell failed, promotes nothing
# half-written, and the same command resumes to the results of a roomy run. Skipped where mounting is not allowed.
add_test(NAME runner.full_disk_loses_nothing
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/runner/full_disk.sh $<TARGET_FILE:equivbench>
          ${CMAKE_CURRENT_SOURCE_DIR}/fixtures ${FIXTURE_PLUGIN_DIR})
set_tests_properties(runner.full_disk_loses_nothing PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# Soak (label `soak`, left out of ./test.sh; `ctest --preset soak`): the smoke study killed with SIGKILL at 20
# random moments and resumed each time ends with the episodes of an uninterrupted run and no orphaned cell.
if(EQUIVBENCH_WITH_BULLET AND EQUIVBENCH_WITH_TORCH)
  add_test(NAME soak.smoke_study_killed_20_times
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/runner/soak_sigkill.sh $<TARGET_FILE:equivbench>
            ${PROJECT_SOURCE_DIR}/studies/smoke.yaml 20 30)
  set_tests_properties(soak.smoke_study_killed_20_times PROPERTIES TIMEOUT 7200 LABELS soak)
endif()
# The same on the fixture study (seconds), in every test run.
add_test(NAME runner.fixture_study_killed_8_times
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/runner/soak_sigkill.sh $<TARGET_FILE:equivbench>
          ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/studies/fixture.yaml 8 2)
set_tests_properties(runner.fixture_study_killed_8_times PROPERTIES TIMEOUT 300
  ENVIRONMENT "EQUIVBENCH_PLUGIN_PATH=${FIXTURE_PLUGIN_DIR};EQUIVBENCH_TEST_CELL_DELAY_MS=300")

# Formatting: every tracked C++ file follows .clang-format, and the check fails on a misformatted file.
add_test(NAME format.tree COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format/check_format.sh ${PROJECT_SOURCE_DIR})
add_test(NAME format.fails_on_a_misformatted_file
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format/check_format.sh ${PROJECT_SOURCE_DIR} tests/format/misformatted.cc)
set_tests_properties(format.fails_on_a_misformatted_file PROPERTIES PASS_REGULAR_EXPRESSION "1 of 1 files are not formatted")

# The single-episode commands refuse a setup the task does not have, as a study file does.
if(EQUIVBENCH_WITH_BULLET)  # the task runs on its default backend
  add_test(NAME cli.expert_refuses_an_unknown_setup
    COMMAND $<TARGET_FILE:equivbench> expert --task cloth_fold --setup upside --episodes 1)
  set_tests_properties(cli.expert_refuses_an_unknown_setup PROPERTIES
    PASS_REGULAR_EXPRESSION "task 'cloth_fold' has no evaluation setup 'upside' \\(it has: original, rot")
  add_test(NAME cli.views_of_one_scene COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/studies/views.sh $<TARGET_FILE:equivbench>)
endif()

# Fuzz targets: their seed corpus replayed here; fuzzed for a bounded time in the fuzz preset.
add_subdirectory(fuzz)
