# light/ suite: charts, baked visibility (sealed rooms, static shadows, radius), the bounce
# against a brute-force reference, thread-count independence, the cache, dynamic light factors.
synmov_test(light_tests
  SOURCES light_test.cpp
  DEPS synmov::light synmov_test_support
  LABELS light)
target_sources(light_tests PRIVATE light_test_main.cpp)
