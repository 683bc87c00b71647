cmake_minimum_required(VERSION 3.25)
project(EquivBench VERSION 0.5.1 LANGUAGES C CXX)  # C: PCL's VTK dependency looks for MPI::MPI_C

# Release by default: the study matrix is compute-bound.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(EQUIVBENCH_WITH_BULLET "Build the Bullet backend" ON)
option(EQUIVBENCH_WITH_ODE "Build the ODE backend" ON)
option(EQUIVBENCH_WITH_SIMBODY "Build the Simbody backend" ON)
option(EQUIVBENCH_WITH_TORCH "Build the LibTorch policy plugins" ON)
option(EQUIVBENCH_WITH_VIDEO "Rollout videos in reports and `rollout --video` (FFmpeg's libraries)" ON)
option(EQUIVBENCH_WITH_REMOTE "Build the remote (robot) backend and robot-server (ZeroMQ, protobuf)" ON)
option(EQUIVBENCH_BUILD_TESTS "Build the test suite" ON)
option(EQUIVBENCH_FUZZ "Link the fuzz targets to libFuzzer (clang; the fuzz preset) instead of their corpus replay" OFF)

include(GNUInstallDirs)
# Build tree mirrors the install layout, so the executable finds its plugins the same way in both.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(EQUIVBENCH_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/equivbench/plugins)
set(EQUIVBENCH_INSTALL_PLUGIN_DIR ${CMAKE_INSTALL_FULL_LIBDIR}/equivbench/plugins)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(EquivBenchPlugin)

find_package(PkgConfig REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(SQLite3 REQUIRED)
# the serial HDF5 through pkg-config: Debian also ships an MPI build, and a CXX-only plugin project
# cannot use CMake's FindHDF5 (it needs the C language)
pkg_check_modules(HDF5_SERIAL REQUIRED IMPORTED_TARGET hdf5-serial)
find_package(Threads REQUIRED)
if(EQUIVBENCH_WITH_TORCH)
  find_package(Torch REQUIRED)  # here: its imported targets must be visible to tests/ too
endif()

add_subdirectory(plugins)
add_subdirectory(harness)
add_subdirectory(tasks)
add_subdirectory(backends)
add_subdirectory(policies)
add_subdirectory(bench)

if(EQUIVBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# --- install: the SDK as a CMake package, the command, the plugins, the shipped YAML ---
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/EquivBenchConfig.cmake.in
  ${CMAKE_BINARY_DIR}/EquivBenchConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/EquivBench)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/EquivBenchConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/EquivBenchConfig.cmake ${CMAKE_BINARY_DIR}/EquivBenchConfigVersion.cmake
  cmake/EquivBenchPlugin.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/EquivBench)
install(EXPORT EquivBenchTargets NAMESPACE EquivBench:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/EquivBench)
install(FILES policies/methods.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/equivbench)
install(DIRECTORY studies/ DESTINATION ${CMAKE_INSTALL_DATADIR}/equivbench/studies)
