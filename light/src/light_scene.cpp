// LightBakeScene: the baked statics and their rays, for per-frame light factors of people and
// for the reference evaluators of tests and benchmarks.
#include <algorithm>
#include <cmath>

#include "light_internal.h"

namespace synmov {

using namespace light_detail;

LightBakeScene::LightBakeScene(const Scene& scene, StaticGeometry baked)
    : lights_(scene.lights), geometry_(std::move(baked)) {
  rays_ = std::make_unique<RayScene>(geometry_);
  std::vector<std::uint32_t> first;
  triangle_owners(geometry_, tri_mesh_, first);
  tri_chart_.resize(tri_mesh_.size());
  for (std::size_t t = 0; t < tri_mesh_.size(); ++t) {
    const Mesh& m = geometry_.meshes[std::size_t(tri_mesh_[t])];
    const bool ok = m.chart >= 0 && std::size_t(m.chart) < geometry_.charts.size() &&
                    m.lightmap.size() == m.positions.size();
    tri_chart_[t] = ok ? m.chart : -1;
  }
  tri_first_ = std::move(first);
}

LightBakeScene::~LightBakeScene() = default;

void LightBakeScene::light_mesh(Mesh& mesh) const {
  const std::size_t nv = mesh.positions.size();
  const int baked = std::min<int>(int(lights_.size()), kMaxBakedLights);
  mesh.light_factor = Mesh::filled_light_factors(1.0f);
  mesh.indirect = glm::vec3(0.0f);
  if (nv == 0) return;
  const std::size_t ns = std::min<std::size_t>(nv, kDynamicSampleVertices);
  for (int l = 0; l < baked; ++l) {
    int reach = 0;
    for (std::size_t s = 0; s < ns; ++s) {
      const glm::dvec3 p(mesh.positions[s * nv / ns]);
      if (!within_radius(lights_[l], p)) continue;
      // The segment starts kSurfaceOffset towards the light: a foot on the floor is not
      // shadowed by the floor it stands on.
      const glm::dvec3 w = lights_[l].position - p;
      const double d = std::sqrt((w.x * w.x + w.y * w.y) + w.z * w.z);
      const glm::dvec3 a = d > kSurfaceOffset ? p + w * (kSurfaceOffset / d) : p;
      if (!rays_->occluded(a, lights_[l].position)) ++reach;
    }
    mesh.light_factor[std::size_t(l)] = float(double(reach) / double(ns));
  }
  glm::dvec3 lo(mesh.positions[0]), hi = lo;
  for (const glm::vec3& p : mesh.positions)
    lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  const glm::dvec3 c = (lo + hi) * 0.5;
  const auto hit = rays_->intersect(c, {0.0, 0.0, -1.0}, kMaxRayDistance);
  if (!hit) return;
  const int chart = tri_chart_[hit->triangle];
  if (chart < 0) return;
  mesh.indirect = sample_chart(geometry_.charts[std::size_t(chart)],
                               lightmap_at(hit->triangle, c + glm::dvec3(0, 0, -hit->distance)))
                      .indirect;
}

glm::vec2 LightBakeScene::lightmap_at(std::uint32_t tri, glm::dvec3 p) const {
  const Mesh& m = geometry_.meshes[std::size_t(tri_mesh_[tri])];
  const std::uint32_t f = tri_first_[tri];
  const glm::dvec3 bc =
      barycentric(p, rays_->vertex(tri, 0), rays_->vertex(tri, 1), rays_->vertex(tri, 2));
  const glm::dvec2 lm = (glm::dvec2(m.lightmap[m.indices[f]]) * bc.x +
                         glm::dvec2(m.lightmap[m.indices[f + 1]]) * bc.y) +
                        glm::dvec2(m.lightmap[m.indices[f + 2]]) * bc.z;
  return glm::vec2(lm);
}

glm::dvec3 LightBakeScene::direct_reference(glm::dvec3 p, glm::dvec3 n) const {
  glm::dvec3 e(0.0);
  const glm::dvec3 lifted = p + n * kSurfaceOffset;
  for (std::size_t l = 0; l < lights_.size(); ++l) {
    if (l < std::size_t(kMaxBakedLights) &&
        (!within_radius(lights_[l], p) || rays_->occluded(lifted, lights_[l].position)))
      continue;
    e += light_term(lights_[l], p, n);
  }
  return e;
}

glm::dvec3 LightBakeScene::indirect_reference(glm::dvec3 p, glm::dvec3 n, int rays,
                                              std::uint64_t seed) const {
  if (rays <= 0) return glm::dvec3(0.0);
  glm::dvec3 u, v;
  tangent_frame(n, u, v);
  const glm::dvec3 o = p + n * kSurfaceOffset;
  RandomStream rs(seed, 0, kLightBounceStream);
  glm::dvec3 sum(0.0);
  for (int s = 0; s < rays; ++s) {
    const double a = rs.uniform(), b = rs.uniform();
    const glm::dvec3 d = cosine_direction(n, u, v, a, b);
    const auto hit = rays_->intersect(o, d, kMaxRayDistance);
    if (!hit) continue;
    const Mesh& m = geometry_.meshes[std::size_t(tri_mesh_[hit->triangle])];
    const glm::dvec3 albedo(geometry_.materials.at(std::size_t(m.material)).albedo);
    sum += albedo * direct_reference(o + d * hit->distance, hit->normal);
  }
  return sum / double(rays);
}

glm::dvec3 LightBakeScene::direct_baked(int chart, glm::vec2 lm, glm::dvec3 p, glm::dvec3 n) const {
  const ChartSample s = sample_chart(geometry_.charts.at(std::size_t(chart)), lm);
  glm::dvec3 e(0.0);
  for (std::size_t l = 0; l < lights_.size(); ++l) {
    const double V = l < std::size_t(kMaxBakedLights) ? double(s.visibility[l]) : 1.0;
    e += light_term(lights_[l], p, n) * V;
  }
  return e;
}

}  // namespace synmov
