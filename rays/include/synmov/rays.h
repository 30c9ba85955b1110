// synmov rays: a static triangle scene for ray queries (Embree 3).
//
// Determinism: Embree only decides WHICH triangle a ray hits (and whether a segment is blocked);
// the hit distance and normal are recomputed in scalar double on that triangle, because
// Embree's float hit distances differ by a few ulp between its SIMD kernels (SSE / AVX2 /
// AVX-512) and outputs must give the same bits on every CPU. The BVH is built with one thread
// so that the choice between triangles sharing an edge does not depend on the core count.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "synmov/lib.h"

namespace synmov {

struct RayHit {
  double distance = 0;         ///< along the unit direction, m
  glm::dvec3 normal{0.0};      ///< unit geometric normal facing the ray origin
  std::uint32_t triangle = 0;  ///< index into the scene's triangle list
};

/// A static triangle scene for rays. Thread-safe queries after construction; movable.
class RayScene {
 public:
  /// Triangles of every mesh of `geometry` (walls, pedestals, paintings...), world metres, in
  /// mesh order then index order (triangle k of the scene is the k-th triangle met that way).
  explicit RayScene(const StaticGeometry& geometry);
  /// A triangle list: 3 vertices per triangle, world metres (a trailing partial triangle is an
  /// error). Vertices are rounded to float, as Embree stores them, and kept so in double.
  explicit RayScene(std::vector<glm::dvec3> triangles);
  ~RayScene();
  RayScene(RayScene&&) noexcept;
  RayScene& operator=(RayScene&&) noexcept;
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  /// Nearest hit within (0, tmax] of a ray with unit direction `dir`; distance and normal come
  /// from a double-precision ray/plane evaluation of the triangle Embree reports.
  std::optional<RayHit> intersect(glm::dvec3 origin, glm::dvec3 dir, double tmax) const;
  /// Whether anything blocks the open segment a-b.
  bool occluded(glm::dvec3 a, glm::dvec3 b) const;
  std::size_t triangle_count() const { return tri_.size() / 3; }
  /// Vertex j (0..2) of triangle t, as stored (float-rounded), world metres.
  glm::dvec3 vertex(std::uint32_t t, int j) const { return tri_[3 * std::size_t(t) + j]; }

 private:
  void build(std::vector<glm::dvec3> vertices);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<glm::dvec3> tri_;  // 3 vertices per triangle, double
};

}  // namespace synmov
