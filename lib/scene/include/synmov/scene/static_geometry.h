// synmov scene: the static world (walls, floors, ceilings, exhibits) as triangle meshes.
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <map>
#include <string>
#include <vector>
#include "synmov/base/image.h"
#include "synmov/scene/model.h"

namespace synmov {

/// Surface description shared by both backends. Texture sampling, if any, is nearest-texel
/// with repeat wrap, texel (i, j) covering uv [i/w, (i+1)/w) x [j/h, (j+1)/h), row 0 at v = 0.
struct Material {
  glm::vec3 albedo{0.7f};  ///< linear RGB in [0, 1]
  int texture = -1;        ///< index into StaticGeometry::textures, or -1; multiplies albedo
};

/// Lights with a baked static visibility (lightmap bit l); also the width of the shadow mask.
/// Lights beyond this many are not baked (they reach everything, V = 1) and cast no shadows.
inline constexpr int kMaxBakedLights = 16;

/// One planar lightmap chart: texels of side `texel_size` metres laid over a planar part of a
/// static mesh. Texel (i, j) (0 <= i < width, 0 <= j < height) is element j * width + i; its
/// centre is at lightmap coordinate (i + 0.5, j + 0.5) (Mesh::lightmap is in texel units).
/// Sampled bilinearly between texel centres, clamped at the chart's edge (docs/shading.md).
struct LightmapChart {
  int width = 0, height = 0;           ///< texels, >= 1
  std::vector<std::uint16_t> visible;  ///< per texel: bit l set when light l reaches it
  std::vector<glm::vec3> indirect;     ///< per texel: indirect irradiance, linear RGB
  std::uint16_t any_visible = 0;       ///< OR of `visible` (lights that reach the chart)
};

/// Triangle mesh in world coordinates. Triangles are counter-clockwise seen from the side the
/// normal points to (outside).
struct Mesh {
  std::string name;
  std::vector<glm::vec3> positions;  ///< world, metres
  std::vector<glm::vec3> normals;    ///< unit, per vertex
  std::vector<glm::vec2> uvs;        ///< per vertex, or empty
  std::vector<std::uint32_t> indices;
  int material = 0;               ///< index into the material table it is drawn with
  std::uint16_t object_id = 0;    ///< static object id, 0 = none
  std::uint16_t instance_id = 0;  ///< person id, 0 = not a person
  /// Baked light (light/): a static mesh split into planar charts has `chart` >= 0 (index into
  /// StaticGeometry::charts) and one lightmap coordinate per vertex, in texel units. Any other
  /// mesh (chart -1: people, unbaked statics) is lit by `light_factor[l]` in [0, 1], the share
  /// of light l that reaches it (1 = unoccluded), plus `indirect` (linear RGB irradiance).
  int chart = -1;
  std::vector<glm::vec2> lightmap;
  std::array<float, kMaxBakedLights> light_factor = filled_light_factors(1.0f);
  glm::vec3 indirect{0.0f};

  static constexpr std::array<float, kMaxBakedLights> filled_light_factors(float v) {
    std::array<float, kMaxBakedLights> a{};
    for (float& x : a) x = v;
    return a;
  }
};

/// What the floor plan and exhibits turn into: the static world, built once per scene.
struct StaticGeometry {
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<Image<std::uint8_t>> textures;          ///< sRGB8, 3 channels
  std::vector<LightmapChart> charts;                  ///< baked light (empty: not baked)
  double texel_size = 0.0;                            ///< metres per chart texel (0: not baked)
  std::map<std::uint16_t, std::string> object_names;  ///< object id -> "room/r1/floor", ...
};

/// Builds walls (with door openings and lintels), floors, ceilings, pedestals and paintings.
/// Deterministic: the same scene gives the same triangles in the same order.
StaticGeometry build_static_geometry(const Scene& scene);

}  // namespace synmov
