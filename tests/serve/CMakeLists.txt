# serve/: PTZ cameras (scene section, motion), the server's lockstep, sharing and abuse
# handling through real gRPC clients on loopback, the session log and its replay. Every case is
# bounded (deadlines of a few seconds on each call; the museum at 64x48 without a bake).
synmov_test(serve_test
  SOURCES test_main.cpp ptz_test.cpp serve_test.cpp
  DEPS synmov::serve synmov::raster synmov_serve_proto
  LABELS serve)
