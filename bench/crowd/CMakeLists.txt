# Co-field crowd vs RVO2's circle figures, corridor counterflow and a door bottleneck
# (crowd_bench), and a long stability stress run with independent checks (crowd_stress).
add_executable(crowd_bench crowd_bench.cpp)
target_link_libraries(crowd_bench PRIVATE synmov::crowd synmov_bench_harness synmov_compile_options)
add_executable(crowd_stress crowd_stress.cpp)
target_link_libraries(crowd_stress PRIVATE synmov::crowd synmov_test_support synmov_bench_harness
  synmov_compile_options)
# A day in the museum with visitors entering and leaving (museum_soak; docs/crowd.md).
add_executable(museum_soak museum_soak.cpp)
target_link_libraries(museum_soak PRIVATE synmov::crowd synmov_compile_options)
