# Golden checks (docs/golden.md): targeted scenes and the built-in museum rendered by both
# backends; per-backend SHA-256 references in golden/refs; software vs GL pixel comparison;
# reproducibility over thread counts and processes. CTest label "golden".
set(golden_defs SYNMOV_GOLDEN_REFS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/refs")
set(golden_deps synmov::lib synmov::world nlohmann_json::nlohmann_json)
if(TARGET synmov_raster)
  list(APPEND golden_defs SYNMOV_GOLDEN_HAVE_RASTER=1)
  list(APPEND golden_deps synmov::raster)
endif()
if(TARGET synmov_gl_backend)
  list(APPEND golden_defs SYNMOV_GOLDEN_HAVE_GL=1)
  list(APPEND golden_deps synmov::gl_backend)
endif()
add_executable(synmov_golden src/golden_main.cpp src/scenes.cpp src/compare.cpp)
target_include_directories(synmov_golden PRIVATE src)
target_compile_definitions(synmov_golden PRIVATE ${golden_defs})
target_link_libraries(synmov_golden PRIVATE ${golden_deps} synmov_compile_options)

set(golden_run $<TARGET_FILE:synmov_golden>)
set(golden_out ${CMAKE_CURRENT_BINARY_DIR})
# The harness's own failure paths (changed hash, missing reference, known pixel differences).
add_test(NAME golden_selftest COMMAND ${golden_run} selftest --out ${golden_out}/selftest)
set_tests_properties(golden_selftest PROPERTIES LABELS golden)
foreach(backend software gl)
  if((backend STREQUAL "software" AND TARGET synmov_raster) OR
     (backend STREQUAL "gl" AND TARGET synmov_gl_backend))
    add_test(NAME golden_refs_${backend}
      COMMAND ${golden_run} refs --backend ${backend} --report ${golden_out}/refs_${backend}.json)
    add_test(NAME golden_repro_${backend}
      COMMAND ${golden_run} repro --backend ${backend} --report ${golden_out}/repro_${backend}.json)
    set_tests_properties(golden_refs_${backend} golden_repro_${backend} PROPERTIES LABELS golden)
  endif()
endforeach()
if(TARGET synmov_raster AND TARGET synmov_world)
  add_test(NAME golden_cull COMMAND ${golden_run} cull --backend software --threads 2
    --report ${golden_out}/cull.json)
  set_tests_properties(golden_cull PROPERTIES LABELS golden)
endif()
if(TARGET synmov_raster AND TARGET synmov_gl_backend)
  add_test(NAME golden_cross COMMAND ${golden_run} cross --report ${golden_out}/cross.json)
  # The museum again at 1280x720 (cross only: no stored references at this size).
  add_test(NAME golden_cross_museum_hd
    COMMAND ${golden_run} cross --only museum --museum-size 1280x720
      --report ${golden_out}/cross_museum_hd.json)
  set_tests_properties(golden_cross golden_cross_museum_hd PROPERTIES LABELS golden)
endif()

# The golden checks share the build tree's light-bake cache (docs/lighting.md).
get_property(golden_tests DIRECTORY PROPERTY TESTS)
if(golden_tests)
  set_tests_properties(${golden_tests} PROPERTIES
    ENVIRONMENT "SYNMOV_CACHE_DIR=${CMAKE_BINARY_DIR}/bake-cache")
endif()

# Same references from a clang++ build: configures a second build tree of synmov_golden only
# (tests, benchmarks and apps off) and runs its reference checks, so the g++ hashes in
# golden/refs must come out of clang++ code too. Off by default (a full second compile);
# scripts or CI turn it on with -DSYNMOV_GOLDEN_CLANG=ON.
option(SYNMOV_GOLDEN_CLANG "Add the golden_clang test (rebuilds the golden check with clang++)" OFF)
if(SYNMOV_GOLDEN_CLANG)
  find_program(SYNMOV_CLANGXX clang++)
  if(SYNMOV_CLANGXX)
    add_test(NAME golden_clang
      COMMAND ${CMAKE_COMMAND}
        -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${CMAKE_BINARY_DIR}/golden-clang
        -DCLANGXX=${SYNMOV_CLANGXX} -DWITH_GL=$<IF:$<TARGET_EXISTS:synmov_gl_backend>,ON,OFF>
        -P ${CMAKE_CURRENT_SOURCE_DIR}/clang_check.cmake)
    set_tests_properties(golden_clang PROPERTIES LABELS "golden;golden-clang" TIMEOUT 1800)
  else()
    message(STATUS "golden: clang++ not found, golden_clang test not added")
  endif()
endif()
