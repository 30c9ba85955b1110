# World benchmark: what culling (cells and portals, shadow-volume skips) saves in the museum
# with people, and a check that culled frames equal unculled ones on every channel.
if(TARGET synmov_raster)
  add_executable(world_bench world_bench.cpp)
  target_link_libraries(world_bench PRIVATE synmov::world synmov::raster synmov::lib
                        synmov_bench_harness synmov_compile_options)
endif()
# Exact checkpoints: the cost of writing and of resuming one against simulating from frame 0.
add_executable(checkpoint_bench checkpoint_bench.cpp)
target_link_libraries(checkpoint_bench PRIVATE synmov::world synmov::lib synmov_bench_harness
                      synmov_compile_options)
