# Checked builds, set from the top-level options:
#  - SYNMOV_SANITIZE: -fsanitize=<list> on every target (library, tests, tools), halting on the
#    first report (-fno-sanitize-recover=all) with frame pointers for readable stacks. Tests
#    run by CTest get the runtime options below unless the environment sets them already.
#  - SYNMOV_GLIBCXX_ASSERTIONS: libstdc++'s checked operator[], front(), back() and friends.
#  - SYNMOV_BUILD_FUZZ: everything the fuzzers reach is instrumented for coverage
#    (fuzzer-no-link; the harnesses add -fsanitize=fuzzer) and sanitized, by default with
#    address,undefined.
if(SYNMOV_BUILD_FUZZ AND SYNMOV_SANITIZE STREQUAL "")
  set(SYNMOV_SANITIZE "address,undefined")
endif()

if(NOT SYNMOV_SANITIZE STREQUAL "")
  set(_synmov_fsanitize "-fsanitize=${SYNMOV_SANITIZE}")
  if(SYNMOV_BUILD_FUZZ)
    set(_synmov_fsanitize "${_synmov_fsanitize},fuzzer-no-link")
  endif()
  add_compile_options(${_synmov_fsanitize} -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${SYNMOV_SANITIZE})

  # CTest reads this file before it runs any test (TEST_INCLUDE_FILES of the top directory) and
  # its environment is the tests' environment: halt on the first report, leak checking on,
  # and the LeakSanitizer suppressions of tests/sanitizers/lsan.supp (Mesa's own allocations).
  set(_synmov_lsan_supp ${PROJECT_SOURCE_DIR}/tests/sanitizers/lsan.supp)
  file(WRITE ${PROJECT_BINARY_DIR}/SynmovSanitizerEnv.cmake
    "if(NOT DEFINED ENV{ASAN_OPTIONS})\n"
    "  set(ENV{ASAN_OPTIONS} \"detect_leaks=1:halt_on_error=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1\")\n"
    "endif()\n"
    "if(NOT DEFINED ENV{UBSAN_OPTIONS})\n"
    "  set(ENV{UBSAN_OPTIONS} \"halt_on_error=1:print_stacktrace=1\")\n"
    "endif()\n"
    "if(NOT DEFINED ENV{LSAN_OPTIONS})\n"
    "  set(ENV{LSAN_OPTIONS} \"suppressions=${_synmov_lsan_supp}:print_suppressions=1\")\n"
    "endif()\n")
  set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY TEST_INCLUDE_FILES
    ${PROJECT_BINARY_DIR}/SynmovSanitizerEnv.cmake)
endif()

if(SYNMOV_GLIBCXX_ASSERTIONS)
  add_compile_definitions(_GLIBCXX_ASSERTIONS)
endif()
