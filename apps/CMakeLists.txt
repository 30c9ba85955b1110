if(NOT TARGET synmov_raster OR NOT TARGET synmov_world)
  message(STATUS "apps: raster/ or world/ not built yet, skipping the synmov program")
  return()
endif()
# Command-line programs. `synmov` links every module that is built; each optional module adds its
# subcommand.
add_executable(synmov
  synmov/main.cpp
  synmov/output.cpp
  synmov/render_command.cpp)
target_link_libraries(synmov PRIVATE synmov::lib synmov::raster synmov::world
  nlohmann_json::nlohmann_json
  synmov_compile_options)
if(TARGET synmov_gl_backend)
  target_link_libraries(synmov PRIVATE synmov::gl_backend)
  target_compile_definitions(synmov PRIVATE SYNMOV_HAVE_GL)
endif()
if(TARGET synmov_fields AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/synmov/fields_command.cpp)
  target_sources(synmov PRIVATE synmov/fields_command.cpp)
  target_link_libraries(synmov PRIVATE synmov::fields)
  target_compile_definitions(synmov PRIVATE SYNMOV_HAVE_FIELDS)
endif()
if(TARGET synmov_characters AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/synmov/strip_command.cpp)
  target_sources(synmov PRIVATE synmov/strip_command.cpp)
  target_link_libraries(synmov PRIVATE synmov::characters)
  target_compile_definitions(synmov PRIVATE SYNMOV_HAVE_CHARACTERS)
endif()
if(TARGET synmov_crowd AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/synmov/simulate_command.cpp)
  target_sources(synmov PRIVATE synmov/simulate_command.cpp)
  target_link_libraries(synmov PRIVATE synmov::crowd)
  target_compile_definitions(synmov PRIVATE SYNMOV_HAVE_CROWD)
endif()
