cmake_minimum_required(VERSION 3.25)
project(synmov VERSION 0.1.0 LANGUAGES C CXX)

# Layout: one module = one folder = one target with a narrow public header
# <module>/include/synmov/<module>.h. Dependencies point one way:
#   lib <- rays <- light; lib <- raster, gl_backend, fields, characters, score; rays <- crowd;
#   crowd, light <- world <- serve <- apps; world <- python
# (serve/ needs gRPC and protobuf: without them it is skipped with a STATUS message, and the
# program has no `serve` or `replay` command)
# (rays, light and crowd need Embree; world is built without crowd, placed people only, when
# SYNMOV_WITH_EMBREE is OFF)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SYNMOV_WITH_GL "Build the OSMesa OpenGL backend (gl_backend/)" ON)
option(SYNMOV_WITH_EMBREE "Build modules that cast rays with Embree 3 (rays/, crowd/, light/)" ON)
option(SYNMOV_BUILD_TESTS "Build the doctest suites in tests/" ON)
option(SYNMOV_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(SYNMOV_BUILD_FUZZ "Build libFuzzer harnesses in fuzz/ (needs clang)" OFF)
# python/ is built when pybind11 (pybind11-dev) and Python 3's development files (python3-dev)
# are found, else skipped with a STATUS message; never under SYNMOV_SANITIZE (python/CMakeLists.txt).
option(SYNMOV_WITH_SERVE "Build the server (serve/: synmov serve, synmov replay; docs/serve.md) when gRPC is found" ON)
option(SYNMOV_WITH_PYTHON "Build the Python module synmov (python/; docs/python.md)" ON)
# Checked builds (cmake/SynmovSanitizers.cmake; README "Building by hand"). SYNMOV_SANITIZE is
# the -fsanitize= list for every target, e.g. "address,undefined"; empty = none, except that a
# fuzz build defaults to address,undefined.
set(SYNMOV_SANITIZE "" CACHE STRING "Sanitizers for every target (-fsanitize=...), e.g. address,undefined")
option(SYNMOV_GLIBCXX_ASSERTIONS "Build with -D_GLIBCXX_ASSERTIONS (bounds-checked libstdc++)" OFF)

include(cmake/SynmovCompileOptions.cmake)
include(cmake/SynmovSanitizers.cmake)

find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# Modules in dependency order. A module folder that does not exist yet is skipped.
foreach(module lib score rays raster gl_backend fields characters crowd light world serve python)
  if(module STREQUAL "serve" AND NOT SYNMOV_WITH_SERVE)
    continue()
  endif()
  if(module STREQUAL "python" AND NOT SYNMOV_WITH_PYTHON)
    continue()
  endif()
  if(module STREQUAL "gl_backend" AND NOT SYNMOV_WITH_GL)
    continue()
  endif()
  if((module STREQUAL "crowd" OR module STREQUAL "rays" OR module STREQUAL "light") AND
     NOT SYNMOV_WITH_EMBREE)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/apps/CMakeLists.txt)
  add_subdirectory(apps)
endif()

# Test-support headers that both tests/ and bench/ use (tests/support/CMakeLists.txt).
if(SYNMOV_BUILD_TESTS OR SYNMOV_BUILD_BENCH)
  add_subdirectory(tests/support)
endif()

if(SYNMOV_BUILD_TESTS OR SYNMOV_BUILD_FUZZ)
  enable_testing()
endif()
if(SYNMOV_BUILD_TESTS)
  find_package(doctest REQUIRED)
  include(doctest)
  add_subdirectory(tests)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/golden/CMakeLists.txt)
    add_subdirectory(golden)
  endif()
endif()
if(SYNMOV_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(SYNMOV_BUILD_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

# cmake --install and cpack: headers, archives, the program, the CMake package synmov::synmov,
# synmov.pc and the Debian package (docs/install.md). Last, so that every module exists.
include(cmake/SynmovInstall.cmake)
