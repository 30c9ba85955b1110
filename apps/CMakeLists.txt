if(NOT TARGET synmov_raster OR NOT TARGET synmov_world)
  message(STATUS "apps: raster/ or world/ not built yet, skipping the synmov program")
  return()
endif()
# Command-line programs. `synmov` links every module that is built; each optional module adds its
# subcommand.
# The subcommands are a static library, so that the option parsers can be fuzzed
# (fuzz/options_fuzz.cpp) without the program's main.
add_library(synmov_cli STATIC
  synmov/dataset_command.cpp
  synmov/dataset_formats.cpp
  synmov/dataset_shard.cpp
  synmov/frame_job.cpp
  synmov/output.cpp
  synmov/render_command.cpp
  synmov/score_command.cpp
  synmov/score_segmentation_command.cpp
  synmov/score_tracking_command.cpp
  synmov/slurm_command.cpp
  synmov/verify_command.cpp)
target_include_directories(synmov_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/synmov)
target_link_libraries(synmov_cli PUBLIC synmov::lib synmov::raster synmov::world synmov::score
  nlohmann_json::nlohmann_json
  PRIVATE synmov_compile_options)
add_executable(synmov synmov/main.cpp)
target_link_libraries(synmov PRIVATE synmov_cli synmov_compile_options)
if(TARGET synmov_gl_backend)
  target_link_libraries(synmov_cli PUBLIC synmov::gl_backend)
  target_compile_definitions(synmov_cli PUBLIC SYNMOV_HAVE_GL)
endif()
if(TARGET synmov_fields AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/synmov/fields_command.cpp)
  target_sources(synmov_cli PRIVATE synmov/fields_command.cpp)
  target_link_libraries(synmov_cli PUBLIC synmov::fields)
  target_compile_definitions(synmov_cli PUBLIC SYNMOV_HAVE_FIELDS)
endif()
if(TARGET synmov_characters AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/synmov/strip_command.cpp)
  target_sources(synmov_cli PRIVATE synmov/strip_command.cpp)
  target_link_libraries(synmov_cli PUBLIC synmov::characters)
  target_compile_definitions(synmov_cli PUBLIC SYNMOV_HAVE_CHARACTERS)
endif()
if(TARGET synmov_crowd AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/synmov/simulate_command.cpp)
  target_sources(synmov_cli PRIVATE synmov/simulate_command.cpp)
  target_link_libraries(synmov_cli PUBLIC synmov::crowd)
  target_compile_definitions(synmov_cli PUBLIC SYNMOV_HAVE_CROWD)
endif()
if(TARGET synmov_serve AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/synmov/serve_command.cpp)
  target_sources(synmov_cli PRIVATE synmov/serve_command.cpp)
  target_link_libraries(synmov_cli PUBLIC synmov::serve)
  target_compile_definitions(synmov_cli PUBLIC SYNMOV_HAVE_SERVE)
endif()

# The program is installed with the library (cmake/SynmovInstall.cmake, docs/install.md).
install(TARGETS synmov RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
