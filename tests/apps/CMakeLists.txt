if(NOT TARGET synmov)
  return()
endif()
synmov_test(apps_test
  SOURCES test_main.cpp readme_example_test.cpp readme_world_example_test.cpp cli_test.cpp
  DEPS synmov::lib synmov::raster synmov::world
  LABELS apps)
target_compile_definitions(apps_test PRIVATE SYNMOV_EXE="$<TARGET_FILE:synmov>")
add_dependencies(apps_test synmov)
