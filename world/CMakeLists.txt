# world/: the people at time t and the complete frame of a camera at time t (statics, posed
# visitors and placed people, draw list, shadow volumes), the one code path the command line,
# the golden checks and library users share. Visitor groups come from crowd/, which needs
# Embree: without it (SYNMOV_WITH_EMBREE=OFF) world is built with placed people only.
synmov_module(world
  SOURCES src/world.cpp src/lens.cpp src/checkpoint.cpp src/driven.cpp src/ptz.cpp
  DEPS synmov::lib synmov::characters)

if(TARGET synmov_crowd)
  target_link_libraries(synmov_world PRIVATE synmov::crowd)
  target_compile_definitions(synmov_world PRIVATE SYNMOV_WORLD_HAVE_CROWD)
endif()
if(TARGET synmov_light)
  target_link_libraries(synmov_world PRIVATE synmov::light)
  target_compile_definitions(synmov_world PRIVATE SYNMOV_WORLD_HAVE_LIGHT)
endif()
