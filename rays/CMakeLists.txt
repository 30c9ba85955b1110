# rays/: static triangle scenes for ray queries with Embree 3. Embree decides which triangle a
# ray hits; the distance and normal are recomputed in double so results do not depend on the
# CPU's SIMD kernels. Used by crowd/ (perception) and light/ (the static light bake).
find_package(embree 3 REQUIRED)

synmov_module(rays
  SOURCES
    src/ray_scene.cpp
  DEPS synmov::lib
  PRIVATE_DEPS embree)
