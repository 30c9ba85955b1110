# lib/: the core in three layers, each a module of its own (base <- scene <- render), and
# synmov::lib, which is all three with the umbrella header synmov/lib.h.
add_subdirectory(base)
add_subdirectory(scene)
add_subdirectory(render)

add_library(synmov_lib INTERFACE)
add_library(synmov::lib ALIAS synmov_lib)
target_include_directories(synmov_lib INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(synmov_lib INTERFACE synmov::base synmov::scene synmov::render)
