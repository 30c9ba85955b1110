// Shadow volumes (docs/shadows.md): caster preparation (welding, 2-manifold check, edge
// adjacency), per-light silhouettes, extrusion to infinity (w = 0 world directions), caps,
// culling by light reach and by the view frustum; exact ray casts in double for the shadow
// instance channel, the labels channel and the stencil agreement check. Everything here is
// shared by both backends, so they rasterize identical volume triangles.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>

#include "synmov/render.h"
#include "synmov/render/mesh_check.h"

namespace synmov {

namespace {

std::string where(const Mesh& m) {
  return "shadow caster '" + m.name + "': ";
}

std::string fmt3(const glm::dvec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.6g, %.6g, %.6g)", p.x, p.y, p.z);
  return buf;
}

// Welds vertices of equal position (exact float bits), checks that the mesh is a closed,
// consistently oriented 2-manifold and records edge adjacency (pair_mesh_edges, the analysis
// check_mesh reports too).
ShadowCaster prepare_caster(const Mesh& mesh, const glm::dmat4& M) {
  ShadowCaster c;
  c.name = mesh.name;
  c.instance_id = mesh.instance_id;
  if (mesh.indices.size() % 3 != 0)
    throw Error(where(mesh) + "index count " + std::to_string(mesh.indices.size()) +
                " is not a multiple of 3");
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const glm::vec3& p = mesh.positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw Error(where(mesh) + "vertex " + std::to_string(i) + " is not finite");
  }
  MeshEdges m = pair_mesh_edges(mesh.positions, mesh.indices, /*weld_equal_positions=*/true);
  if (m.out_of_range_triangles)
    throw Error(where(mesh) + "index " + std::to_string(m.first_out_of_range_index) +
                " out of range");
  for (const std::uint32_t i : m.first_vertex) {
    const glm::vec3& p = mesh.positions[i];
    c.positions.push_back(glm::dvec3(p));
    const glm::dvec4 cl = M * glm::dvec4(glm::dvec3(p), 1.0);
    // The same rounding as make_draw_list, so the front cap coincides with the mesh.
    c.clip.push_back(glm::vec4(float(cl.x), float(cl.y), float(cl.z), float(cl.w)));
  }
  c.indices = std::move(m.indices);
  if (c.indices.empty()) throw Error(where(mesh) + "has no triangles");
  if (m.bad_edge_triangles != 0) {
    const std::size_t n = m.bad_edge_triangles;
    throw Error(where(mesh) + "not a closed, consistently oriented 2-manifold: the edge " +
                fmt3(c.positions[m.bad_edge_lo]) + " - " + fmt3(c.positions[m.bad_edge_hi]) +
                " is in " + std::to_string(n) + " triangle(s)" +
                (n == 2 ? " traversed in the same direction" : "") +
                " (shadow volumes need exactly 2, in opposite directions)");
  }
  c.neighbour = std::move(m.neighbour);
  const std::size_t nt = c.indices.size() / 3;
  c.lo = glm::dvec3(std::numeric_limits<double>::infinity());
  c.hi = -c.lo;
  for (const glm::dvec3& p : c.positions) {
    c.lo = glm::min(c.lo, p);
    c.hi = glm::max(c.hi, p);
  }
  for (std::size_t t0 = 0; t0 < nt; t0 += kShadowRayGroup) {
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi = -lo;
    for (std::size_t t = t0; t < std::min(nt, t0 + kShadowRayGroup); ++t)
      for (int e = 0; e < 3; ++e) {
        lo = glm::min(lo, c.positions[c.indices[3 * t + e]]);
        hi = glm::max(hi, c.positions[c.indices[3 * t + e]]);
      }
    c.group_lo.push_back(lo);
    c.group_hi.push_back(hi);
  }
  return c;
}

// Distance (metres) beyond which light `l` contributes exactly nothing (its range window,
// docs/shading.md), with a slack for the float evaluation of the window at the pixel; +inf
// for a light without a window.
double light_reach(const ShadingLight& l) {
  if (!(l.inv_radius2 > 0.0f)) return std::numeric_limits<double>::infinity();
  const double radius = 1.0 / std::sqrt(double(l.inv_radius2));
  return radius * (1.0 + kReachRelativeSlack) + kReachSlack;
}

double box_distance(const glm::dvec3& p, const glm::dvec3& lo, const glm::dvec3& hi) {
  const glm::dvec3 q = glm::clamp(p, lo, hi);
  return glm::length(p - q);
}

// True when the shadow volume of box [lo, hi] from light L, up to distance `reach` from L,
// lies wholly outside one frustum plane (x >= -w, x <= w, y >= -w, y <= w, z >= 0).
bool volume_outside_frustum(const glm::dmat4& M, const glm::dvec3& L, const glm::dvec3& lo,
                            const glm::dvec3& hi, double reach) {
  const double dmin = box_distance(L, lo, hi);
  if (!(dmin > 0.0)) return false;  // light inside the box: keep
  const bool infinite = !std::isfinite(reach);
  const double scale = infinite ? 0.0 : reach / dmin;
  // Rows of M: r[i] . (X, 1) is clip coordinate i.
  glm::dvec4 r[4];
  for (int i = 0; i < 4; ++i) r[i] = glm::dvec4(M[0][i], M[1][i], M[2][i], M[3][i]);
  const glm::dvec4 planes[5] = {r[3] + r[0], r[3] - r[0], r[3] + r[1], r[3] - r[1], r[2]};
  for (const glm::dvec4& P : planes) {
    bool all_out = true;
    for (int i = 0; i < 8 && all_out; ++i) {
      const glm::dvec3 c{(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z};
      if (!(glm::dot(P, glm::dvec4(c, 1.0)) < 0.0)) all_out = false;
      const glm::dvec3 d = c - L;
      if (infinite) {
        if (glm::dot(P, glm::dvec4(d, 0.0)) > 0.0) all_out = false;
      } else if (!(glm::dot(P, glm::dvec4(L + d * scale, 1.0)) < 0.0)) {
        all_out = false;
      }
    }
    if (all_out) return true;
  }
  return false;
}

// `facing` is scratch space (one flag per triangle), kept by the caller across volumes.
void emit_volume(ShadowVolumes& sv, const ShadowCaster& c, const glm::dvec3& L, const glm::dmat4& M,
                 std::vector<std::array<glm::dvec3, 2>>& silhouette,
                 std::vector<std::uint8_t>& facing) {
  DrawList& out = sv.volumes;
  const std::uint32_t near_base = std::uint32_t(out.vertices.size());
  const std::size_t nv = c.positions.size();
  DrawVertex dv{};
  for (std::size_t i = 0; i < nv; ++i) {
    dv.clip = c.clip[i];
    out.vertices.push_back(dv);
  }
  const std::uint32_t inf_base = std::uint32_t(out.vertices.size());
  for (std::size_t i = 0; i < nv; ++i) {
    // The direction away from the light as a point at infinity (w = 0): its clip z equals its
    // clip w (both the camera-frame z of the direction), so it lands at window depth 1 and is
    // never far-clipped; behind the camera it is near-clipped.
    const glm::dvec4 cl = M * glm::dvec4(c.positions[i] - L, 0.0);
    dv.clip = glm::vec4(float(cl.x), float(cl.y), float(cl.z), float(cl.w));
    out.vertices.push_back(dv);
  }
  const std::size_t nt = c.indices.size() / 3;
  facing.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const glm::dvec3& a = c.positions[c.indices[3 * t]];
    const glm::dvec3& b = c.positions[c.indices[3 * t + 1]];
    const glm::dvec3& d = c.positions[c.indices[3 * t + 2]];
    facing[t] = glm::dot(glm::cross(b - a, d - a), L - a) > 0.0;
  }
  const std::size_t before = out.indices.size();
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t* v = &c.indices[3 * t];
    if (facing[t]) {
      // Front cap: the light-facing triangle itself (outward = towards the light).
      for (int e = 0; e < 3; ++e) out.indices.push_back(near_base + v[e]);
      // Sides: each silhouette edge a->b (as this light-facing triangle runs it) becomes the
      // quad (b, a, a_inf), (b, a_inf, b_inf), facing away from the triangle's interior.
      for (int e = 0; e < 3; ++e) {
        if (facing[c.neighbour[3 * t + e]]) continue;
        const std::uint32_t a = v[e], b = v[(e + 1) % 3];
        const std::uint32_t q[6] = {near_base + b, near_base + a, inf_base + a,
                                    near_base + b, inf_base + a,  inf_base + b};
        out.indices.insert(out.indices.end(), q, q + 6);
        silhouette.push_back({c.positions[a], c.positions[b]});
      }
    } else {
      // Back cap: the triangle facing away, projected to infinity, same winding (seen from
      // beyond, its outside faces the viewer as it did).
      for (int e = 0; e < 3; ++e) out.indices.push_back(inf_base + v[e]);
    }
  }
  sv.stats.volume_triangles += std::int64_t((out.indices.size() - before) / 3);
}

}  // namespace

ShadowVolumes build_shadow_volumes(std::span<const Mesh> casters,
                                   std::span<const ShadingLight> lights, const Camera& camera,
                                   const ShadowCulling& culling) {
  ShadowVolumes sv;
  sv.camera = camera;
  sv.lights.assign(lights.begin(), lights.end());
  const glm::dmat4 M = camera.clip_from_world();
  for (const Mesh& m : casters)
    if (!m.indices.empty()) sv.casters.push_back(prepare_caster(m, M));
  const int n_lights = std::min<int>(int(lights.size()), kMaxShadowLights);
  sv.stats.lights = n_lights;
  sv.stats.casters = int(sv.casters.size());
  sv.drawn.resize(lights.size());
  sv.silhouettes.resize(lights.size());
  DrawList& out = sv.volumes;
  out.width = camera.width;
  out.height = camera.height;
  out.near = float(camera.near);
  out.materials.push_back(Material{});
  // First the culling decisions, then the volumes: so the buffers are sized once (a volume has
  // exactly 2 vertices per caster vertex and 3 cap indices per triangle, plus 6 per silhouette
  // edge, reserved at a quarter of the caps) instead of growing through copies. The emission
  // order, hence every byte, is the same as deciding and emitting in one pass.
  std::size_t n_vertices = 0, n_cap_indices = 0;
  for (int li = 0; li < n_lights; ++li) {
    if (!((culling.lights >> li) & 1u)) {
      sv.stats.volumes_not_needed += int(sv.casters.size());
      continue;
    }
    const glm::dvec3 L(lights[li].position);
    const double reach = light_reach(lights[li]);
    for (std::uint32_t ci = 0; ci < sv.casters.size(); ++ci) {
      const ShadowCaster& c = sv.casters[ci];
      if (culling.reach && !(box_distance(L, c.lo, c.hi) <= reach)) {
        ++sv.stats.volumes_out_of_reach;
        continue;
      }
      if (culling.view && volume_outside_frustum(M, L, c.lo, c.hi, reach)) {
        ++sv.stats.volumes_outside_view;
        continue;
      }
      sv.drawn[li].push_back(ci);
      n_vertices += 2 * c.positions.size();
      n_cap_indices += c.indices.size();
    }
  }
  out.vertices.reserve(n_vertices);
  out.indices.reserve(n_cap_indices + n_cap_indices / 4);
  std::vector<std::uint8_t> facing;
  for (int li = 0; li < n_lights; ++li) {
    if (sv.drawn[li].empty()) continue;
    const glm::dvec3 L(lights[li].position);
    DrawBatch batch;
    batch.first_index = std::uint32_t(out.indices.size());
    for (const std::uint32_t ci : sv.drawn[li]) {
      emit_volume(sv, sv.casters[ci], L, M, sv.silhouettes[li], facing);
      ++sv.stats.volumes_drawn;
    }
    batch.index_count = std::uint32_t(out.indices.size()) - batch.first_index;
    if (batch.index_count == 0) continue;
    out.batches.push_back(batch);
    sv.light_of_batch.push_back(li);
  }
  return sv;
}

std::uint16_t needed_shadow_lights(const DrawList& list) {
  std::uint16_t need = 0;
  const int n = std::min<int>(int(list.lights.size()), kMaxShadowLights);
  for (const DrawBatch& b : list.batches) {
    if (b.chart >= 0) {
      need |= (*list.charts)[b.chart].any_visible;
    } else {
      for (int l = 0; l < n; ++l)
        if (b.light_factor[l] > 0.0f) need |= std::uint16_t(1u << l);
    }
  }
  return std::uint16_t(need & ((1u << n) - 1u));
}

glm::dvec3 back_project(const Camera& cam, int x, int y, double z) {
  const glm::dvec3 pc((double(x) - cam.cx) / cam.fx * z, (double(y) - cam.cy) / cam.fy * z, z);
  return glm::transpose(cam.R) * (pc - cam.t);
}

namespace {

// Slab test of the segment p + s d, s in [0, 1], against the box [lo, hi]: false when it
// misses, else the entry parameter in [0, 1].
bool segment_box_entry(const glm::dvec3& p, const glm::dvec3& d, const glm::dvec3& lo,
                       const glm::dvec3& hi, double& entry) {
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) {
      if (p[k] < lo[k] || p[k] > hi[k]) return false;
      continue;
    }
    double a = (lo[k] - p[k]) / d[k], b = (hi[k] - p[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  entry = t0;
  return true;
}

bool segment_hits_box(const glm::dvec3& p, const glm::dvec3& d, const glm::dvec3& lo,
                      const glm::dvec3& hi) {
  double entry;
  return segment_box_entry(p, d, lo, hi, entry);
}

// A triangle as Moller-Trumbore uses it: vertex a and the edges b - a, c - a (precomputed once
// per caster triangle for the per-pixel casts).
struct RayTriangle {
  glm::dvec3 a, e1, e2;
};

// Moller-Trumbore in double on a precomputed triangle: the segment parameter of the hit, or +inf.
double segment_triangle_pre(const glm::dvec3& p, const glm::dvec3& d, const RayTriangle& tri) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const glm::dvec3 h = glm::cross(d, tri.e2);
  const double det = glm::dot(tri.e1, h);
  if (det == 0.0) return kInf;
  const double inv = 1.0 / det;
  const glm::dvec3 s = p - tri.a;
  const double u = glm::dot(s, h) * inv;
  if (u < 0.0 || u > 1.0) return kInf;
  const glm::dvec3 q = glm::cross(s, tri.e1);
  const double v = glm::dot(d, q) * inv;
  if (v < 0.0 || u + v > 1.0) return kInf;
  return glm::dot(tri.e2, q) * inv;
}

// Blocked lights (bits) among `filter` for point p; nearest blocker's instance id.
std::uint16_t cast(const ShadowVolumes& sv, const glm::dvec3& p, std::uint32_t filter,
                   std::uint16_t* nearest_instance) {
  std::uint16_t mask = 0;
  double best = std::numeric_limits<double>::infinity();
  std::uint16_t best_id = 0;
  const int n = std::min<int>(int(sv.lights.size()), kMaxShadowLights);
  for (int li = 0; li < n; ++li) {
    if (!((filter >> li) & 1u) || sv.drawn[li].empty()) continue;
    const glm::dvec3 d = glm::dvec3(sv.lights[li].position) - p;
    const double len = glm::length(d);
    if (!(len > kShadowRayOffset)) continue;
    const double t_min = kShadowRayOffset / len;
    double t_light = std::numeric_limits<double>::infinity();
    std::uint16_t id_light = 0;
    for (const std::uint32_t ci : sv.drawn[li]) {
      const ShadowCaster& c = sv.casters[ci];
      if (!segment_hits_box(p, d, c.lo, c.hi)) continue;
      const std::size_t nt = c.indices.size() / 3;
      for (std::size_t g = 0; g < c.group_lo.size(); ++g) {
        if (!segment_hits_box(p, d, c.group_lo[g], c.group_hi[g])) continue;
        const std::size_t t_end = std::min(nt, (g + 1) * kShadowRayGroup);
        for (std::size_t t = g * kShadowRayGroup; t < t_end; ++t) {
          const double s = segment_triangle(p, d, c.positions[c.indices[3 * t]],
                                            c.positions[c.indices[3 * t + 1]],
                                            c.positions[c.indices[3 * t + 2]]);
          if (s > t_min && s < 1.0 && s < t_light) {
            t_light = s;
            id_light = c.instance_id;
          }
        }
      }
    }
    if (std::isfinite(t_light)) {
      mask |= std::uint16_t(1u << li);
      if (t_light * len < best) {
        best = t_light * len;
        best_id = id_light;
      }
    }
  }
  if (nearest_instance != nullptr) *nearest_instance = best_id;
  return mask;
}

// Slack (segment parameter, dimensionless, segments have parameter range [0, 1]) when skipping a
// caster whose box entry lies beyond the best hit so far: the entry and the triangle hit are
// computed by different roundings (about 1e-16 relative), so a box is skipped only when it
// starts clearly beyond.
constexpr double kBoxSkipSlack = 1.0e-9;

// Nearest blocker of point p over the lights in `filter`, equal to cast()'s nearest_instance
// bit for bit: the same box tests and triangle tests decide which hits exist; casters are
// visited in increasing order of box entry and skipped once their box starts beyond the best
// hit, and ties keep what cast() keeps (first caster in drawn order, first triangle in index
// order, first light).
struct FastCaster {
  std::vector<RayTriangle> tris;
};
struct Candidate {
  double entry;
  std::uint32_t order;  // position in sv.drawn[li], or group index within a caster
};
// Nearest box entry first; equal entries in drawn (or group) order.
bool nearer_entry(const Candidate& x, const Candidate& y) {
  return x.entry < y.entry || (x.entry == y.entry && x.order < y.order);
}

std::uint16_t nearest_blocker(const ShadowVolumes& sv, const std::vector<FastCaster>& fc,
                              const glm::dvec3& p, std::uint32_t filter,
                              std::vector<Candidate>& cand, std::vector<Candidate>& groups) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double best = kInf;
  std::uint16_t best_id = 0;
  const int n = std::min<int>(int(sv.lights.size()), kMaxShadowLights);
  for (int li = 0; li < n; ++li) {
    if (!((filter >> li) & 1u) || sv.drawn[li].empty()) continue;
    const glm::dvec3 d = glm::dvec3(sv.lights[li].position) - p;
    const double len = glm::length(d);
    if (!(len > kShadowRayOffset)) continue;
    const double t_min = kShadowRayOffset / len;
    const std::vector<std::uint32_t>& drawn = sv.drawn[li];
    cand.clear();
    for (std::uint32_t k = 0; k < drawn.size(); ++k) {
      const ShadowCaster& c = sv.casters[drawn[k]];
      double entry = 0.0;
      if (segment_box_entry(p, d, c.lo, c.hi, entry)) cand.push_back({entry, k});
    }
    std::sort(cand.begin(), cand.end(), nearer_entry);
    // A later light only matters when its hit is nearer than `best` (strict, as in cast()).
    const double cap = best / len;
    double t_light = kInf;
    std::uint32_t order_light = 0;
    std::uint16_t id_light = 0;
    std::uint32_t tri_light = 0;
    for (const Candidate& k : cand) {
      if (k.entry > std::min(t_light, cap) + kBoxSkipSlack) break;
      const std::uint32_t ci = drawn[k.order];
      const ShadowCaster& c = sv.casters[ci];
      const std::vector<RayTriangle>& tris = fc[ci].tris;
      const std::size_t nt = tris.size();
      // The caster's triangle groups the segment enters, nearest entry first.
      groups.clear();
      for (std::uint32_t g = 0; g < c.group_lo.size(); ++g) {
        double entry = 0.0;
        if (segment_box_entry(p, d, c.group_lo[g], c.group_hi[g], entry))
          groups.push_back({entry, g});
      }
      std::sort(groups.begin(), groups.end(), nearer_entry);
      for (const Candidate& g : groups) {
        if (g.entry > std::min(t_light, cap) + kBoxSkipSlack) break;
        const std::size_t t_end = std::min(nt, std::size_t(g.order + 1) * kShadowRayGroup);
        for (std::size_t t = std::size_t(g.order) * kShadowRayGroup; t < t_end; ++t) {
          const double s = segment_triangle_pre(p, d, tris[t]);
          // cast() keeps the first of equal hits in (caster order, triangle order).
          if (s > t_min && s < 1.0 &&
              (s < t_light ||
               (s == t_light && (k.order < order_light ||
                                 (k.order == order_light && std::uint32_t(t) < tri_light))))) {
            t_light = s;
            order_light = k.order;
            tri_light = std::uint32_t(t);
            id_light = c.instance_id;
          }
        }
      }
    }
    if (std::isfinite(t_light) && t_light * len < best) {
      best = t_light * len;
      best_id = id_light;
    }
  }
  return best_id;
}

// fb.shadow_instance for every pixel with a mask bit and a surface, rows split over `threads`
// workers taking rows one at a time (each row written by exactly one worker, so the image does
// not depend on the worker count).
void fill_shadow_instance(const ShadowVolumes& sv, int threads, const Image<float>& depth,
                          const Image<std::uint16_t>& mask, Image<std::uint16_t>& out) {
  std::vector<FastCaster> fc(sv.casters.size());
  for (std::size_t ci = 0; ci < sv.casters.size(); ++ci) {
    const ShadowCaster& c = sv.casters[ci];
    const std::size_t nt = c.indices.size() / 3;
    fc[ci].tris.resize(nt);
    for (std::size_t t = 0; t < nt; ++t) {
      const glm::dvec3& a = c.positions[c.indices[3 * t]];
      fc[ci].tris[t] = {a, c.positions[c.indices[3 * t + 1]] - a,
                        c.positions[c.indices[3 * t + 2]] - a};
    }
  }
  const int W = depth.width, H = depth.height;
  // Candidate lists per worker: scratch only, cleared for every pixel.
  struct Scratch {
    std::vector<Candidate> cand, groups;
  };
  std::vector<Scratch> scratch(std::size_t(std::clamp(threads, 1, std::max(1, H))));
  parallel_for(
      threads, std::size_t(H),
      [&](std::size_t b, std::size_t e, int w) {
        Scratch& s = scratch[std::size_t(w)];
        for (int y = int(b); y < int(e); ++y)
          for (int x = 0; x < W; ++x) {
            const std::uint16_t m = mask.at(x, y);
            const float z = depth.at(x, y);
            if (m == 0 || !std::isfinite(z)) continue;
            out.at(x, y) =
                nearest_blocker(sv, fc, back_project(sv.camera, x, y, z), m, s.cand, s.groups);
          }
      },
      1);
}

// Distance between segments [p0, p1] and [q0, q1] (closest points, clamped), metres.
double segment_distance(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& q0,
                        const glm::dvec3& q1) {
  const glm::dvec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  double s = 0.0, t = 0.0;
  if (a <= 0.0 && e <= 0.0) return glm::length(r);
  if (a <= 0.0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = glm::dot(d1, r);
    if (e <= 0.0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = glm::dot(d1, d2), den = a * e - b * b;
      s = den > 0.0 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return glm::length((p0 + d1 * s) - (q0 + d2 * t));
}

}  // namespace

double segment_triangle(const glm::dvec3& p, const glm::dvec3& d, const glm::dvec3& a,
                        const glm::dvec3& b, const glm::dvec3& c) {
  return segment_triangle_pre(p, d, RayTriangle{a, b - a, c - a});
}

std::uint16_t ray_cast_shadow(const ShadowVolumes& shadows, const glm::dvec3& p,
                              std::uint16_t* nearest_instance, std::uint16_t lights) {
  return cast(shadows, p, lights, nearest_instance);
}

void finish_shadow_channels(const DrawList& list, const RenderOptions& options,
                            const Image<float>& depth, const Image<std::uint16_t>& instance,
                            const ShadowShading& shading, FrameBuffers& fb) {
  const int W = list.width, H = list.height;
  SYNMOV_INVARIANT(shading.lost.width == W && shading.lost.height == H &&
                       shading.darkened.width == W && shading.darkened.height == H,
                   "shadow_shading_has_frame_size");
  // The shadow channel keeps the lost lights only where the label rule holds, so that a
  // non-zero shadow pixel, a 50 label (outside people) and a visibly darker pixel coincide.
  Image<std::uint16_t> mask(W, H, 1, 0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (shading.darkened.at(x, y) != 0) mask.at(x, y) = shading.lost.at(x, y);
  if (options.channels & kChannelShadow) {
    fb.shadow = mask;
    fb.shadow_instance = Image<std::uint16_t>(W, H, 1, 0);
    if (list.shadows != nullptr)
      fill_shadow_instance(*list.shadows, options.threads, depth, mask, fb.shadow_instance);
  }
  if (options.channels & kChannelLabels) {
    // CDnet 2014: 0 static, 50 hard shadow, 85 outside the region of interest, 170 unknown
    // (boundary band), 255 moving object (a person).
    Image<std::uint8_t> lab(W, H, 1, 0);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        if (instance.at(x, y) != 0)
          lab.at(x, y) = 255;
        else if (mask.at(x, y) != 0)
          lab.at(x, y) = 50;
      }
    apply_label_region_rules(lab, options);
    fb.labels = std::move(lab);
  }
}

void apply_label_region_rules(Image<std::uint8_t>& lab, const RenderOptions& options) {
  const int W = lab.width, H = lab.height;
  if (options.roi_mask != nullptr) {
    const Image<std::uint8_t>& roi = *options.roi_mask;
    if (roi.width != W || roi.height != H || roi.channels != 1)
      throw Error("render options: ROI mask is " + std::to_string(roi.width) + "x" +
                  std::to_string(roi.height) + "x" + std::to_string(roi.channels) +
                  ", the frame is " + std::to_string(W) + "x" + std::to_string(H) + "x1");
  }
  if (options.label_boundary_band) {
    const Image<std::uint8_t> base = lab;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        if (base.at(x, y) == 255) continue;
        bool near_person = false;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int u = x + dx, v = y + dy;
            if (u >= 0 && v >= 0 && u < W && v < H && base.at(u, v) == 255) near_person = true;
          }
        if (near_person) lab.at(x, y) = 170;
      }
  }
  const auto& r = options.roi_rect;
  const bool use_rect = r[2] > r[0];
  if (options.roi_mask != nullptr || use_rect)
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const bool inside = options.roi_mask != nullptr
                                ? options.roi_mask->at(x, y) != 0
                                : (x >= r[0] && x < r[2] && y >= r[1] && y < r[3]);
        if (!inside) lab.at(x, y) = 85;
      }
}

ShadowAgreement compare_shadow_mask(const ShadowVolumes& sv, const Image<float>& depth,
                                    const Image<std::uint16_t>& mask, int stride,
                                    double edge_distance) {
  ShadowAgreement a;
  if (stride < 1) throw Error("compare_shadow_mask: stride must be >= 1");
  const int n = std::min<int>(int(sv.lights.size()), kMaxShadowLights);
  for (int y = 0; y < depth.height; y += stride)
    for (int x = 0; x < depth.width; x += stride) {
      const float z = depth.at(x, y);
      if (!std::isfinite(z)) continue;
      const glm::dvec3 p = back_project(sv.camera, x, y, z);
      const std::uint16_t ray = cast(sv, p, 0xffffu, nullptr);
      const std::uint16_t st = mask.at(x, y);
      for (int li = 0; li < n; ++li) {
        ++a.sampled;
        if (((ray ^ st) >> li & 1u) == 0) continue;
        ++a.disagree;
        const glm::dvec3 L(sv.lights[li].position);
        double dmin = std::numeric_limits<double>::infinity();
        for (const auto& e : sv.silhouettes[li])
          dmin = std::min(dmin, segment_distance(p, L, e[0], e[1]));
        if (dmin > edge_distance) ++a.disagree_far;
      }
    }
  return a;
}

}  // namespace synmov
