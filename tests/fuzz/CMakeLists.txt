# Fuzz targets for the inputs a user hands the harness: study files, the point clouds of `act`, HDF5
# datasets, and the policy checkpoints of `act --checkpoint` (every policy plugin the build has). Each
# defines LLVMFuzzerTestOneInput. With EQUIVBENCH_FUZZ (the `fuzz` preset: clang,
# libFuzzer, AddressSanitizer and UBSan) each is a fuzzer that ctest runs for EQUIVBENCH_FUZZ_SECONDS
# from its corpus; otherwise each is linked to a replay main and ctest runs it over its seed corpus
# (corpus/<target>/: valid files, damaged ones, and every input that ever crashed a target).
set(EQUIVBENCH_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzz target runs in the fuzz preset")
set(fuzz_targets study cloud dataset checkpoint)
set(fuzz_libs_study equivbench_core)
set(fuzz_libs_cloud equivbench_taskkit)
set(fuzz_libs_dataset equivbench_dataset)
set(fuzz_libs_checkpoint equivbench_loader)
foreach(target ${fuzz_targets})
  add_executable(fuzz_${target} fuzz_${target}.cc)
  target_link_libraries(fuzz_${target} PRIVATE ${fuzz_libs_${target}})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  if(target STREQUAL "checkpoint")
    # the readers under test are the plugins themselves, loaded from this build's plugin directory
    target_compile_definitions(fuzz_checkpoint PRIVATE EQUIVBENCH_FUZZ_PLUGIN_DIR="${EQUIVBENCH_PLUGIN_OUTPUT_DIR}")
    foreach(plugin equivact pointnet_bc pointcontrast_bc knn_bc)
      if(TARGET ${plugin})
        add_dependencies(fuzz_checkpoint ${plugin})
      endif()
    endforeach()
  endif()
  if(EQUIVBENCH_FUZZ)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    # new inputs and crashes go to the build tree; the committed corpus is only read
    set(library_fault "")
    if(target STREQUAL "dataset")
      set(library_fault --library-fault libhdf5)
    endif()
    add_test(NAME fuzz.${target}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_${target}> ${EQUIVBENCH_FUZZ_SECONDS}
              ${corpus} ${CMAKE_CURRENT_BINARY_DIR}/fuzz-${target} ${library_fault})
    set_tests_properties(fuzz.${target} PROPERTIES TIMEOUT 1800)
  else()
    target_sources(fuzz_${target} PRIVATE fuzz_replay.cc)
    add_test(NAME fuzz.${target}_corpus COMMAND fuzz_${target} ${corpus})
  endif()
endforeach()
