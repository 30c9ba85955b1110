# crowd/ suites: time to impact, obstacles and rays, dynamics stability, and (with fields/) the
# visitor-group simulation.
set(_crowd_tests
  time_to_impact_test.cpp
  obstacles_rays_test.cpp
  dynamics_test.cpp
  kinematic_test.cpp)
if(TARGET synmov_fields)
  list(APPEND _crowd_tests simulation_test.cpp)
endif()
synmov_test(crowd_tests
  SOURCES ${_crowd_tests}
  DEPS synmov::crowd synmov_test_support
  LABELS crowd)
target_sources(crowd_tests PRIVATE crowd_test_main.cpp)
