synmov_test(fields_test
  SOURCES test_main.cpp grid_test.cpp distance_test.cpp interest_test.cpp
  DEPS synmov::fields synmov::lib synmov_test_support
  LABELS fields)
