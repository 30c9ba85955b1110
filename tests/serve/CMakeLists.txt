# serve/: PTZ cameras (scene section, motion), the server's lockstep, sharing and abuse
# handling through real gRPC clients on loopback, the session log and its replay. Every case is
# bounded (deadlines of a few seconds on each call; the museum at 64x48 without a bake).
synmov_test(serve_test
  SOURCES test_main.cpp ptz_test.cpp serve_test.cpp
  DEPS synmov::serve synmov::raster synmov_serve_proto
  LABELS serve)

# The Python client against the program (label python: run in the optimised stages only, as the
# other read-back tests; tests/python/CMakeLists.txt).
find_program(SYNMOV_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SYNMOV_SERVE_PYTHONPATH AND TARGET synmov AND SYNMOV_PYTHON3)
  add_test(NAME python_serve_client
    COMMAND ${SYNMOV_PYTHON3} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/test_serve_client.py
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python_serve_client PROPERTIES LABELS "python;serve" TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${SYNMOV_SERVE_PYTHONPATH};SYNMOV_BIN=$<TARGET_FILE:synmov>;SYNMOV_SOURCE_DIR=${PROJECT_SOURCE_DIR};SYNMOV_CACHE_DIR=${PROJECT_BINARY_DIR}/bake-cache;SYNMOV_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
endif()
