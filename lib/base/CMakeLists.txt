# lib/base: errors, named invariants, random streams, maths, images, hashes and the parallel-for.
# Depends on nothing of synmov.
find_package(OpenSSL REQUIRED)
synmov_module(base
  SOURCES
    src/errors.cpp
    src/parallel.cpp
    src/random.cpp
    src/sha256.cpp
  DEPS glm::glm Threads::Threads
  PRIVATE_DEPS OpenSSL::Crypto)
