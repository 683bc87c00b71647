# Simbody 3.7 from Debian: the package config gives include dir and the SimTK libraries.
find_package(Simbody REQUIRED CONFIG)
equivbench_add_plugin(simbody KIND backend SOURCES simbody_backend.cc)
target_include_directories(simbody SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
target_link_libraries(simbody PRIVATE ${Simbody_LIBRARIES})
# Simbody 3.7's index types define operator== in a way C++20's reversed candidates make ambiguous
set_target_properties(simbody PROPERTIES CXX_STANDARD 17)
target_link_libraries(simbody PRIVATE equivbench_backend_kit)
