# Light bake benchmark: bake time and texel count per texel size on the built-in museum, the
# error of the baked direct light and of the bounce against per-point ray-traced references.
add_executable(light_bench light_bench.cpp)
target_link_libraries(light_bench PRIVATE synmov::light synmov::lib synmov_bench_harness
                      synmov_compile_options)
