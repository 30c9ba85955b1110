// Meshes built in code for tests and benchmarks (synmov::lib only).
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <string>

#include "synmov/lib.h"

namespace synmov::test {

/// The axis-aligned box [lo, hi] (world metres) with 24 vertices, 4 per face with the face's
/// normal (as characters' meshes duplicate vertices per face, so a shadow caster must be welded
/// before its adjacency is known), faces counter-clockwise seen from outside.
inline Mesh box_mesh(const std::string& name, glm::dvec3 lo, glm::dvec3 hi,
                     std::uint16_t instance) {
  Mesh m;
  m.name = name;
  m.instance_id = instance;
  const glm::dvec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z},
                           {lo.x, hi.y, lo.z}, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z},
                           {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                           {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (const auto& f : faces) {
    const glm::dvec3 n = glm::normalize(glm::cross(c[f[1]] - c[f[0]], c[f[2]] - c[f[0]]));
    const std::uint32_t base = std::uint32_t(m.positions.size());
    for (int k = 0; k < 4; ++k) {
      m.positions.push_back(glm::vec3(c[f[k]]));
      m.normals.push_back(glm::vec3(n));
    }
    for (std::uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + k);
  }
  return m;
}

}  // namespace synmov::test
