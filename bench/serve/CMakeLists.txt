# The server under load: frames per second and latency with 1, 4 and 16 lockstep clients on one
# view and on four, against the in-process render of the same frames in the same run.
add_executable(serve_bench serve_bench.cpp)
target_link_libraries(serve_bench PRIVATE synmov::serve synmov::raster synmov_serve_proto
                      synmov_bench_harness synmov_compile_options)
