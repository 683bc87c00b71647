# Bullet 3.24 from Debian, single precision (pkg-config `bullet`; never mix with bullet-float64).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
equivbench_add_plugin(bullet KIND backend SOURCES bullet_backend.cc)
target_link_libraries(bullet PRIVATE PkgConfig::BULLET)
target_link_libraries(bullet PRIVATE equivbench_backend_kit)
