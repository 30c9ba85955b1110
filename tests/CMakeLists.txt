# One folder of doctest suites per module; a module's suite is added when the module is built.
foreach(module lib score raster gl_backend shadows fields characters crowd light world serve apps python)
  if(TARGET synmov_${module} OR module STREQUAL "apps" OR
     (module STREQUAL "shadows" AND TARGET synmov_raster) OR
     (module STREQUAL "python" AND TARGET synmov))
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
      add_subdirectory(${module})
    endif()
  endif()
endforeach()

# The installed package: cmake --install, find_package, pkg-config, cpack (tests/package/).
if(TARGET synmov)
  add_subdirectory(package)
endif()

# Reproduction across x86-64 CPUs: the synmov binary natively and under qemu-x86_64 with a CPU
# model without AVX/FMA and one with AVX2+FMA, every output file compared (docs/golden.md).
# About two minutes on two cores; skipped (77) where qemu-x86_64 or iinfo is missing.
if(TARGET synmov)
  add_test(NAME repro_qemu
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repro/qemu_repro.sh $<TARGET_FILE:synmov>
            ${CMAKE_CURRENT_BINARY_DIR}/repro_qemu)
  set_tests_properties(repro_qemu PROPERTIES LABELS repro TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()

# Hostile inputs (tests/hostile/): every malformed scene and command line is refused with its
# exact message, within 10 s, without a crash and without writing outside --out. About a minute
# of one core (some 240 runs of the program).
if(TARGET synmov)
  add_test(NAME hostile_corpus
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile/run_corpus.sh $<TARGET_FILE:synmov>
            ${CMAKE_CURRENT_BINARY_DIR}/hostile_corpus)
  set_tests_properties(hostile_corpus PROPERTIES LABELS "apps;hostile" TIMEOUT 600
    ENVIRONMENT "SYNMOV_CACHE_DIR=${PROJECT_BINARY_DIR}/bake-cache")
endif()

# Sharded datasets on a real Slurm (tests/slurm/): the script starts its own munged, slurmctld
# and slurmd, runs a 4-task array through `synmov slurm --submit`, cancels and requeues a task,
# and compares the merged manifest with the one-process run's. Root and Debian's slurm-wlm and
# munge needed (scripts/install-deps.sh), else skipped (77). About 40 s.
if(TARGET synmov)
  add_test(NAME slurm_array
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_array_test.sh $<TARGET_FILE:synmov>
            ${CMAKE_CURRENT_BINARY_DIR}/slurm_array)
  set_tests_properties(slurm_array PROPERTIES LABELS slurm TIMEOUT 240 SKIP_RETURN_CODE 77
    ENVIRONMENT "SYNMOV_CACHE_DIR=${PROJECT_BINARY_DIR}/bake-cache")
endif()
