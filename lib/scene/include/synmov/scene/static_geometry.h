// synmov scene: the static world (walls, floors, ceilings, exhibits) as triangle meshes.
#pragma once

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
};

/// What the floor plan and exhibits turn into: the static world, built once per scene.
struct StaticGeometry {
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<Image<std::uint8_t>> textures;          ///< sRGB8, 3 channels
  std::map<std::uint16_t, std::string> object_names;  ///< object id -> "room/r1/floor", ...
};

/// Builds walls (with door openings and lintels), floors, ceilings, pedestals and paintings.
/// Deterministic: the same scene gives the same triangles in the same order.
StaticGeometry build_static_geometry(const Scene& scene);

}  // namespace synmov
