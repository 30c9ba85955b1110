# light/: the static light bake (planar lightmap charts: light visibility and one diffuse
# bounce) and per-frame light factors of moving meshes (docs/lighting.md). Rays via rays/.
synmov_module(light
  SOURCES
    src/charts.cpp
    src/bake.cpp
    src/cache.cpp
    src/light_scene.cpp
  DEPS synmov::lib synmov::rays)
