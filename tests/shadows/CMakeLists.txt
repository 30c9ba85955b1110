set(shadows_deps synmov_test_support synmov::raster synmov::lib)
set(shadows_defs "")
if(TARGET synmov_gl_backend)
  list(APPEND shadows_deps synmov::gl_backend)
  list(APPEND shadows_defs SYNMOV_SHADOWS_HAVE_GL=1)
endif()
if(TARGET synmov_characters)
  list(APPEND shadows_deps synmov::characters)
  list(APPEND shadows_defs SYNMOV_SHADOWS_HAVE_CHARACTERS=1)
endif()
synmov_test(shadows_test
  SOURCES test_main.cpp shadows_test.cpp
  DEPS ${shadows_deps}
  LABELS shadows)
target_compile_definitions(shadows_test PRIVATE ${shadows_defs})
