# Backend plugins, one folder each (physics.md). Each engine is optional.
if(EQUIVBENCH_WITH_BULLET)
  add_subdirectory(bullet)
endif()
if(EQUIVBENCH_WITH_ODE)
  add_subdirectory(ode)
endif()
