# Compile options shared by every synmov target.
#
# Determinism rule: no target that computes an output may contract a*b+c into an FMA on its
# own or use fast-math. Where a fused multiply-add is wanted (to match llvmpipe) the code calls
# std::fma explicitly, which rounds the same on every CPU.
add_library(synmov_compile_options INTERFACE)
target_compile_options(synmov_compile_options INTERFACE
  -ffp-contract=off -fno-fast-math
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wno-unused-parameter>
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
# x86-64 without -march: SSE2 float arithmetic, no x87 excess precision, identical on any
# x86-64 machine. Do not add -march=native to output-computing targets.

# synmov_module(NAME SOURCES ... [DEPS ...]): one module = one static library with its public
# header in <module>/include and private code in <module>/src.
function(synmov_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(synmov_${name} STATIC ${M_SOURCES})
  add_library(synmov::${name} ALIAS synmov_${name})
  target_include_directories(synmov_${name}
    PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(synmov_${name} PUBLIC ${M_DEPS} PRIVATE synmov_compile_options ${M_PRIVATE_DEPS})
  set_target_properties(synmov_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# synmov_test(NAME SOURCES ... DEPS ...): a doctest executable registered with CTest.
function(synmov_test name)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_DEPS} doctest::doctest synmov_compile_options)
  target_compile_definitions(${name} PRIVATE
    SYNMOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SYNMOV_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # Every test bakes light into one cache in the build tree, never into the user's home.
  doctest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}"
    ENVIRONMENT "SYNMOV_CACHE_DIR=${PROJECT_BINARY_DIR}/bake-cache")
endfunction()
