# world/: the people at a frame and the frame a camera sees, and the baked light through it.
set(world_test_deps synmov::world synmov::raster)
if(TARGET synmov_gl_backend)
  list(APPEND world_test_deps synmov::gl_backend)
endif()
synmov_test(world_test
  SOURCES test_main.cpp world_test.cpp routes_test.cpp light_world_test.cpp lens_test.cpp checkpoint_test.cpp
  DEPS ${world_test_deps}
  LABELS world)
if(TARGET synmov_gl_backend)
  target_compile_definitions(world_test PRIVATE SYNMOV_TEST_HAVE_GL)
endif()
