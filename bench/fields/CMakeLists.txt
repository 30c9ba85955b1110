# Accuracy vs run time of the distance-field methods against the exact visibility-graph
# reference, on the built-in museum and the test plans (docs/fields.md has the table).
add_executable(fields_bench fields_bench.cpp)
target_link_libraries(fields_bench PRIVATE synmov::fields synmov::lib synmov_test_support
  synmov_bench_harness synmov_compile_options)
