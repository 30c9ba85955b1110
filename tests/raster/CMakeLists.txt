synmov_test(raster_test
  SOURCES test_main.cpp raster_test.cpp
  DEPS synmov::raster synmov::lib synmov_test_support
  LABELS raster)
# Pixel-for-pixel comparison with Mesa llvmpipe, when the GL backend is built.
if(TARGET synmov_gl_backend)
  synmov_test(raster_vs_gl_test
    SOURCES test_main.cpp raster_vs_gl_test.cpp
    DEPS synmov::raster synmov::gl_backend synmov::lib
    LABELS raster gl_backend)
endif()
