# The plugin SDK: ABI headers (EquivBench::sdk), the dataset library (EquivBench::dataset),
# the host-side loader (linked into the harness), and an example plugin.
file(STRINGS sdk/include/equivbench/plugin.h abi_line REGEX "^#define EQUIVBENCH_ABI_VERSION ")
string(REGEX REPLACE ".* ([0-9]+)$" "\\1" EQUIVBENCH_ABI_VERSION "${abi_line}")
set(EQUIVBENCH_ABI_VERSION ${EQUIVBENCH_ABI_VERSION} PARENT_SCOPE)

add_library(equivbench_sdk INTERFACE)
add_library(EquivBench::sdk ALIAS equivbench_sdk)
target_include_directories(equivbench_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/sdk/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(equivbench_sdk INTERFACE cxx_std_17)
set_target_properties(equivbench_sdk PROPERTIES EXPORT_NAME sdk)

add_library(equivbench_dataset STATIC sdk/src/dataset.cc)
add_library(EquivBench::dataset ALIAS equivbench_dataset)
target_link_libraries(equivbench_dataset PUBLIC equivbench_sdk PRIVATE PkgConfig::HDF5_SERIAL)
set_target_properties(equivbench_dataset PROPERTIES EXPORT_NAME dataset POSITION_INDEPENDENT_CODE ON)

add_library(equivbench_loader STATIC loader/plugin_loader.cc)
target_include_directories(equivbench_loader PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/loader)
target_link_libraries(equivbench_loader PUBLIC equivbench_sdk ${CMAKE_DL_LIBS})
target_compile_definitions(equivbench_loader PRIVATE EQUIVBENCH_INSTALL_PLUGIN_DIR="${EQUIVBENCH_INSTALL_PLUGIN_DIR}")

install(TARGETS equivbench_sdk equivbench_dataset EXPORT EquivBenchTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY sdk/include/equivbench DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_subdirectory(example)
