# crowd/: co-field dynamics of museum visitors (paper Section 3) with Embree 3 rays (rays/).
# The dynamics core needs only lib; the leader motion and interest gradient come from fields/
# and the animation classes, look-at joints and posed meshes from characters/ (adapters in
# src/leader_source.cpp and src/character_bridge.cpp).
synmov_module(crowd
  SOURCES
    src/core.cpp
    src/ray_scene.cpp
    src/leader_source.cpp
    src/character_bridge.cpp
    src/simulation.cpp
    src/paths_image.cpp
  DEPS synmov::lib synmov::rays)

if(TARGET synmov_fields)
  target_link_libraries(synmov_crowd PUBLIC synmov::fields)
  target_compile_definitions(synmov_crowd PRIVATE SYNMOV_CROWD_HAVE_FIELDS)
endif()
if(TARGET synmov_characters)
  target_link_libraries(synmov_crowd PUBLIC synmov::characters)
  target_compile_definitions(synmov_crowd PRIVATE SYNMOV_CROWD_HAVE_CHARACTERS)
endif()
