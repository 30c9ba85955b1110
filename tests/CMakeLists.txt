# One folder of doctest suites per module; a module's suite is added when the module is built.
foreach(module lib raster gl_backend shadows fields characters crowd world apps)
  if(TARGET synmov_${module} OR module STREQUAL "apps" OR
     (module STREQUAL "shadows" AND TARGET synmov_raster))
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
      add_subdirectory(${module})
    endif()
  endif()
endforeach()
