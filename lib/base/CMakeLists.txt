# lib/base: errors, named invariants, random streams, images and hashes. Depends on nothing
# of synmov.
find_package(OpenSSL REQUIRED)
synmov_module(base
  SOURCES
    src/errors.cpp
    src/random.cpp
    src/sha256.cpp
  DEPS glm::glm Threads::Threads
  PRIVATE_DEPS OpenSSL::Crypto)
