# world/: the people at a frame and the frame a camera sees.
synmov_test(world_test
  SOURCES test_main.cpp world_test.cpp
  DEPS synmov::world synmov::raster
  LABELS world)
