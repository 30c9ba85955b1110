# Test-support code shared by the test suites and the benchmarks: synthetic worlds built in code
# and checkers written independently of the code they check. Not library API (the library's
# modules never include it), so it is a target of its own instead of a public header; tests and
# benches link it rather than reaching into each other's folders.
#   crowd_test_util.h  wall-box worlds, wall-crossing and step checkers (needs synmov::crowd)
#   test_plans.h       small floor plans (synmov::lib)
add_library(synmov_test_support INTERFACE)
target_include_directories(synmov_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(synmov_test_support INTERFACE synmov::lib)
