# lib/scene: scene model, JSON loader and validator, built-in museum, camera, floor-plan
# layout and static geometry. Depends on base.
# Embed scenes/museum.json as raw string literals (re-run when the file changes).
set(SYNMOV_MUSEUM_JSON ${PROJECT_SOURCE_DIR}/scenes/museum.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SYNMOV_MUSEUM_JSON})
file(READ ${SYNMOV_MUSEUM_JSON} museum_text)
set(museum_delim "synmov_museum")
string(FIND "${museum_text}" ")${museum_delim}\"" museum_clash)
if(NOT museum_clash EQUAL -1)
  message(FATAL_ERROR "scenes/museum.json contains the raw-string delimiter )${museum_delim}\"")
endif()
set(SYNMOV_MUSEUM_CHUNK 4096)
string(LENGTH "${museum_text}" museum_len)
set(SYNMOV_MUSEUM_CHUNKS "")
set(museum_pos 0)
while(museum_pos LESS museum_len)
  string(SUBSTRING "${museum_text}" ${museum_pos} ${SYNMOV_MUSEUM_CHUNK} museum_piece)
  string(APPEND SYNMOV_MUSEUM_CHUNKS "    R\"${museum_delim}(${museum_piece})${museum_delim}\",\n")
  math(EXPR museum_pos "${museum_pos} + ${SYNMOV_MUSEUM_CHUNK}")
endwhile()
configure_file(src/museum_json.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/museum_json.cpp @ONLY)

synmov_module(scene
  SOURCES
    src/camera.cpp
    src/cells.cpp
    src/floor_plan.cpp
    src/obstacle_map.cpp
    src/plan_router.cpp
    src/scene_loader.cpp
    src/scene_museum.cpp
    src/scene_validate.cpp
    src/static_geometry.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/museum_json.cpp
  DEPS synmov::base
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
