# Benchmarks: each hot path reports run time against error. Built with the same flags as the
# library (no fast-math), run by hand or by scripts/bench.sh; never part of the test suite.
add_library(synmov_bench_harness INTERFACE)
target_include_directories(synmov_bench_harness INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/harness)
foreach(module lib raster gl_backend shadows fields characters crowd light python)
  if((TARGET synmov_${module} OR (module STREQUAL "shadows" AND TARGET synmov_raster)) AND
     EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
# world/: culling in the museum with people (needs the software renderer too); truth/: ground
# truth channels; io/: writing the files of museum frames.
if(TARGET synmov_world AND TARGET synmov_raster AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/world/CMakeLists.txt)
  add_subdirectory(world)
  add_subdirectory(truth)
  add_subdirectory(io)
endif()
# serve/: the server under load with lockstep clients (bench/serve).
if(TARGET synmov_serve AND TARGET synmov_raster AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/serve/CMakeLists.txt)
  add_subdirectory(serve)
endif()
