# One folder of doctest suites per module; a module's suite is added when the module is built.
foreach(module lib raster gl_backend shadows fields characters crowd world apps)
  if(TARGET synmov_${module} OR module STREQUAL "apps" OR
     (module STREQUAL "shadows" AND TARGET synmov_raster))
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
      add_subdirectory(${module})
    endif()
  endif()
endforeach()

# Reproduction across x86-64 CPUs: the synmov binary natively and under qemu-x86_64 with a CPU
# model without AVX/FMA and one with AVX2+FMA, every output file compared (docs/golden.md).
# About two minutes on two cores; skipped (77) where qemu-x86_64 or iinfo is missing.
if(TARGET synmov)
  add_test(NAME repro_qemu
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repro/qemu_repro.sh $<TARGET_FILE:synmov>
            ${CMAKE_CURRENT_BINARY_DIR}/repro_qemu)
  set_tests_properties(repro_qemu PROPERTIES LABELS repro TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()
