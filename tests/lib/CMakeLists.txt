synmov_test(lib_test
  SOURCES
    test_main.cpp
    core_test.cpp
    detmath_test.cpp
    floor_plan_test.cpp
    lens_test.cpp
    binary_io_test.cpp
    parallel_test.cpp
    scene_loader_test.cpp
    static_geometry_test.cpp
  DEPS synmov::lib nlohmann_json::nlohmann_json
  LABELS lib)
