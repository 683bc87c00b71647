# ODE 0.16.2 from Debian (double precision: precision.h defines dDOUBLE).
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
equivbench_add_plugin(ode KIND backend SOURCES ode_backend.cc)
target_link_libraries(ode PRIVATE PkgConfig::ODE)
target_link_libraries(ode PRIVATE equivbench_backend_kit)
