// Shared between the bake, the cache and LightBakeScene: chart layout, the per-light term of
// docs/shading.md in double, hemisphere directions.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "synmov/light.h"

namespace synmov::light_detail {

/// One triangle of a chart: its 3-D vertices (float positions in double) and their chart
/// coordinates in metres along the chart axes.
struct ChartTriangle {
  glm::dvec3 p[3];
  glm::dvec2 q[3];
};

/// Where a chart lies: plane normal (the triangles' winding side), in-plane axes u, v
/// (orthonormal, v = n x u) and the plane coordinates (metres) of the corner of texel (0, 0).
struct ChartFrame {
  glm::dvec3 n{0.0}, u{0.0}, v{0.0};
  glm::dvec2 origin{0.0};
  std::vector<ChartTriangle> triangles;
};

/// The split geometry with charts sized (visible / indirect zero-filled) and each chart's frame.
struct ChartLayout {
  StaticGeometry geometry;
  std::vector<ChartFrame> frames;  // one per chart, chart k = output mesh k
};

ChartLayout build_chart_layout(const StaticGeometry& statics, double texel_size);

/// In-plane axes of unit normal n: u from the world axis least aligned with n (x before y
/// before z on ties), made orthogonal to n; v = n x u.
void tangent_frame(glm::dvec3 n, glm::dvec3& u, glm::dvec3& v);

/// intensity x (cosine / attenuation) x window of light `l` at p with unit normal n, in the
/// operation order of docs/shading.md, in double, without the visibility factor. 0 at d = 0.
glm::dvec3 light_term(const PointLight& l, glm::dvec3 p, glm::dvec3 n);

/// Whether p is strictly inside the light's radius (the window is exactly 0 beyond it).
bool within_radius(const PointLight& l, glm::dvec3 p);

/// Unit direction of the cosine-weighted hemisphere about n (frame u, v) for (a, b) in [0, 1)^2.
glm::dvec3 cosine_direction(glm::dvec3 n, glm::dvec3 u, glm::dvec3 v, double a, double b);

/// Barycentric coordinates of p (on or near the triangle's plane) in triangle a, b, c, from
/// the projection onto the plane; (1/3, 1/3, 1/3) for a degenerate triangle.
glm::dvec3 barycentric(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c);

/// For every triangle of a RayScene built from `g` (mesh order, index order): its mesh and the
/// triangle's first index position in that mesh.
void triangle_owners(const StaticGeometry& g, std::vector<int>& mesh,
                     std::vector<std::uint32_t>& first);

}  // namespace synmov::light_detail
