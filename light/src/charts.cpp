// Planar charts: each static mesh's triangles grouped by plane, each group an output mesh with
// lightmap coordinates (docs/lighting.md, "Charts"). Also the small geometric helpers the bake
// and LightBakeScene share.
#include <algorithm>
#include <cmath>
#include <string>

#include "light_internal.h"
#include "synmov/base/detmath.h"

namespace synmov::light_detail {

namespace {

// A triangle whose |e1 x e2| is at most this share of |e1| |e2| (the sine of its sharpest angle
// pair) has no reliable plane: it is treated as zero-area and dropped.
constexpr double kDegenerateSine = 1e-12;

double dot3(glm::dvec3 a, glm::dvec3 b) {
  return (a.x * b.x + a.y * b.y) + a.z * b.z;
}
glm::dvec3 cross3(glm::dvec3 a, glm::dvec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double len3(glm::dvec3 a) {
  return std::sqrt(dot3(a, a));
}

struct Group {
  glm::dvec3 n;
  double d;
  std::vector<std::uint32_t> tris;  // first index position of each triangle
};

}  // namespace

void tangent_frame(glm::dvec3 n, glm::dvec3& u, glm::dvec3& v) {
  const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
  glm::dvec3 a(0.0);
  if (ax <= ay && ax <= az)
    a.x = 1;
  else if (ay <= az)
    a.y = 1;
  else
    a.z = 1;
  const double an = dot3(a, n);
  u = a - an * n;
  u = u / len3(u);
  v = cross3(n, u);
  v = v / len3(v);
}

glm::dvec3 light_term(const PointLight& l, glm::dvec3 p, glm::dvec3 n) {
  const glm::dvec3 w = l.position - p;
  const double d = std::sqrt((w.x * w.x + w.y * w.y) + w.z * w.z);
  if (!(d > 0)) return glm::dvec3(0.0);
  const glm::dvec3 L = w / d;
  const double cosine = std::max(0.0, (n.x * L.x + n.y * L.y) + n.z * L.z);
  const double denom = (double(l.constant) + double(l.linear) * d) + double(l.quadratic) * (d * d);
  const double inv_r2 = 1.0 / (l.radius * l.radius);
  const double r2 = (d * d) * inv_r2;
  const double f = std::max(0.0, 1.0 - r2 * r2);
  const double k = (cosine / denom) * (f * f);
  return glm::dvec3(l.intensity) * k;
}

bool within_radius(const PointLight& l, glm::dvec3 p) {
  const glm::dvec3 w = l.position - p;
  return (w.x * w.x + w.y * w.y) + w.z * w.z < l.radius * l.radius;
}

glm::dvec3 cosine_direction(glm::dvec3 n, glm::dvec3 u, glm::dvec3 v, double a, double b) {
  // Malley's method: a uniform point on the unit disc lifted to the hemisphere has density
  // cos(theta) / pi.
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  const double r = std::sqrt(a);
  double s = 0, c = 0;
  det::sincos(kTwoPi * b, s, c);
  const double z = std::sqrt(std::max(0.0, 1.0 - a));
  const glm::dvec3 d = (u * (r * c) + v * (r * s)) + n * z;
  return d / len3(d);
}

glm::dvec3 barycentric(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
  const glm::dvec3 e1 = b - a, e2 = c - a, w = p - a;
  const double d11 = dot3(e1, e1), d12 = dot3(e1, e2), d22 = dot3(e2, e2);
  const double w1 = dot3(w, e1), w2 = dot3(w, e2);
  const double det = d11 * d22 - d12 * d12;
  if (!(det > 0)) return glm::dvec3(1.0 / 3.0);
  const double beta = (d22 * w1 - d12 * w2) / det, gamma = (d11 * w2 - d12 * w1) / det;
  return {1.0 - beta - gamma, beta, gamma};
}

void triangle_owners(const StaticGeometry& g, std::vector<int>& mesh,
                     std::vector<std::uint32_t>& first) {
  mesh.clear();
  first.clear();
  for (std::size_t m = 0; m < g.meshes.size(); ++m)
    for (std::size_t k = 0; k + 2 < g.meshes[m].indices.size(); k += 3) {
      mesh.push_back(int(m));
      first.push_back(std::uint32_t(k));
    }
}

ChartLayout build_chart_layout(const StaticGeometry& statics, double ts) {
  ChartLayout out;
  StaticGeometry& g = out.geometry;
  g.materials = statics.materials;
  g.textures = statics.textures;
  g.object_names = statics.object_names;
  g.texel_size = ts;
  std::int64_t total = 0;
  for (const Mesh& m : statics.meshes) {
    const auto pos = [&](std::uint32_t i) -> glm::dvec3 {
      if (i >= m.positions.size())
        throw Error("light: mesh '" + m.name + "' has an index beyond its vertices");
      const glm::dvec3 p(m.positions[i]);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw Error("light: mesh '" + m.name + "' has a non-finite vertex position");
      return p;
    };
    // Group the triangles by plane: the first group whose plane matches, else a new group.
    std::vector<Group> groups;
    for (std::size_t k = 0; k + 2 < m.indices.size(); k += 3) {
      const glm::dvec3 p0 = pos(m.indices[k]), p1 = pos(m.indices[k + 1]),
                       p2 = pos(m.indices[k + 2]);
      const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0, c = cross3(e1, e2);
      const double cl = len3(c);
      if (!(cl > kDegenerateSine * (len3(e1) * len3(e2)))) continue;
      const glm::dvec3 n = c / cl;
      Group* hit = nullptr;
      for (Group& gr : groups) {
        const glm::dvec3 dn = n - gr.n;
        if (std::abs(dn.x) > kPlaneNormalTolerance || std::abs(dn.y) > kPlaneNormalTolerance ||
            std::abs(dn.z) > kPlaneNormalTolerance)
          continue;
        if (std::abs(dot3(gr.n, p0) - gr.d) > kPlaneOffsetTolerance ||
            std::abs(dot3(gr.n, p1) - gr.d) > kPlaneOffsetTolerance ||
            std::abs(dot3(gr.n, p2) - gr.d) > kPlaneOffsetTolerance)
          continue;
        hit = &gr;
        break;
      }
      if (!hit) {
        groups.push_back({n, dot3(n, p0), {}});
        hit = &groups.back();
      }
      hit->tris.push_back(std::uint32_t(k));
    }
    const bool has_normals = m.normals.size() == m.positions.size();
    const bool has_uvs = m.uvs.size() == m.positions.size();
    for (const Group& gr : groups) {
      ChartFrame f;
      f.n = gr.n;
      tangent_frame(gr.n, f.u, f.v);
      Mesh o;
      o.name = m.name;
      o.material = m.material;
      o.object_id = m.object_id;
      o.instance_id = m.instance_id;
      o.light_factor = m.light_factor;
      o.indirect = m.indirect;
      o.chart = int(g.charts.size());
      // Vertices in order of first use by the group's triangles.
      std::vector<std::uint32_t> remap(m.positions.size(), UINT32_MAX);
      std::vector<glm::dvec2> q;
      for (std::uint32_t k : gr.tris) {
        ChartTriangle t;
        for (int j = 0; j < 3; ++j) {
          const std::uint32_t i = m.indices[k + j];
          if (remap[i] == UINT32_MAX) {
            remap[i] = std::uint32_t(o.positions.size());
            o.positions.push_back(m.positions[i]);
            if (has_normals) o.normals.push_back(m.normals[i]);
            if (has_uvs) o.uvs.push_back(m.uvs[i]);
            const glm::dvec3 p(m.positions[i]);
            q.push_back({dot3(p, f.u), dot3(p, f.v)});
          }
          o.indices.push_back(remap[i]);
          t.p[j] = glm::dvec3(m.positions[i]);
          t.q[j] = q[remap[i]];
        }
        f.triangles.push_back(t);
      }
      glm::dvec2 lo = q[0], hi = q[0];
      for (const glm::dvec2& x : q) lo = glm::min(lo, x), hi = glm::max(hi, x);
      // Bounds plus half a texel on each side: texel 0's centre sits on the lowest vertex.
      const double wf = (hi.x - lo.x) / ts + 1.0, hf = (hi.y - lo.y) / ts + 1.0;
      if (!(wf <= double(kMaxImageSide)) || !(hf <= double(kMaxImageSide)))
        throw Error("light: mesh '" + m.name + "' has a planar part of " +
                    std::to_string(hi.x - lo.x) + " x " + std::to_string(hi.y - lo.y) +
                    " m, more than " + std::to_string(kMaxImageSide) + " texels of " +
                    std::to_string(ts) + " m on a side; use a larger texel size");
      LightmapChart chart;
      // The highest vertex lies at wf - 0.5 texels, at or below the last texel's centre.
      chart.width = std::max(1, int(std::ceil(wf)));
      chart.height = std::max(1, int(std::ceil(hf)));
      f.origin = lo - glm::dvec2(0.5 * ts);
      total += std::int64_t(chart.width) * chart.height;
      if (total > kMaxBakeTexels)
        throw Error("light: the bake needs more than " + std::to_string(kMaxBakeTexels) +
                    " texels at " + std::to_string(ts) + " m; use a larger texel size");
      chart.visible.assign(std::size_t(chart.width) * chart.height, 0);
      chart.indirect.assign(std::size_t(chart.width) * chart.height, glm::vec3(0.0f));
      for (const glm::dvec2& x : q)
        o.lightmap.push_back(
            glm::vec2(float((x.x - f.origin.x) / ts), float((x.y - f.origin.y) / ts)));
      g.charts.push_back(std::move(chart));
      g.meshes.push_back(std::move(o));
      out.frames.push_back(std::move(f));
    }
  }
  return out;
}

}  // namespace synmov::light_detail
