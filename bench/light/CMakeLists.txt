# Light bake benchmark: bake time and texel count per texel size on the built-in museum, the
# error of the baked direct light and of the bounce against per-point ray-traced references;
# with world/ and raster/, the frame time and the error of rendered museum frames against a
# per-pixel ray-traced reference.
add_executable(light_bench light_bench.cpp)
target_link_libraries(light_bench PRIVATE synmov::light synmov::lib synmov_bench_harness
                      synmov_compile_options)
if(TARGET synmov_world AND TARGET synmov_raster)
  target_link_libraries(light_bench PRIVATE synmov::world synmov::raster)
  target_compile_definitions(light_bench PRIVATE SYNMOV_BENCH_WITH_WORLD)
endif()
