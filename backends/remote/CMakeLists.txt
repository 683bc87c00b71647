# The remote backend: a robot behind the robot protocol (ZeroMQ + protobuf, docs/hardware.md), and the
# protocol library it shares with `equivbench robot-server` and the tests. The library is shared, not
# static: the harness process loads the plugin and also serves robots, and protobuf allows one
# registration of a message type per process.
find_package(Protobuf REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)

add_library(equivbench_robot_protocol SHARED robot_protocol.cc proto/equivbench_robot.proto)
protobuf_generate(TARGET equivbench_robot_protocol LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/proto PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(equivbench_robot_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}
  ${CMAKE_CURRENT_BINARY_DIR}/proto)  # protoc writes proto/equivbench_robot.pb.h and includes it by that path
target_link_libraries(equivbench_robot_protocol PUBLIC equivbench_sdk protobuf::libprotobuf PkgConfig::ZMQ)
install(TARGETS equivbench_robot_protocol LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES proto/equivbench_robot.proto DESTINATION ${CMAKE_INSTALL_DATADIR}/equivbench/proto)

equivbench_add_plugin(remote KIND backend SOURCES remote_backend.cc)
target_link_libraries(remote PRIVATE equivbench_robot_protocol)
set_target_properties(remote PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
