# equivbench_add_plugin(<target> KIND <policy|backend|task> SOURCES ...)
#
# Builds an EquivBench plugin: a MODULE library named <kind>_<target>.so with hidden visibility and
# -Wl,-z,defs (a missing symbol fails at link time, not at dlopen). Works in this tree and, through
# find_package(EquivBench), outside it.
function(equivbench_add_plugin target)
  cmake_parse_arguments(ARG "" "KIND;OUTPUT_DIR" "SOURCES" ${ARGN})
  if(NOT ARG_KIND)
    message(FATAL_ERROR "equivbench_add_plugin(${target}): KIND is required")
  endif()
  add_library(${target} MODULE ${ARG_SOURCES})
  if(TARGET EquivBench::sdk)
    target_link_libraries(${target} PRIVATE EquivBench::sdk)
  else()
    target_link_libraries(${target} PRIVATE equivbench_sdk)
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    OUTPUT_NAME "${ARG_KIND}_${target}"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  # every symbol resolved at link time, except in sanitizer builds (the fuzz preset), whose runtime the
  # executable that loads the plugin provides
  if(NOT EQUIVBENCH_FUZZ)
    target_link_options(${target} PRIVATE "LINKER:-z,defs")
  endif()
  if(ARG_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIR})
  elseif(DEFINED EQUIVBENCH_PLUGIN_OUTPUT_DIR)
    # a plugin of the EquivBench tree itself: built beside the others and installed with them
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${EQUIVBENCH_PLUGIN_OUTPUT_DIR})
    install(TARGETS ${target} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/equivbench/plugins)
  endif()
endfunction()
