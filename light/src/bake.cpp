// The static light bake: per chart texel, which lights reach it and one diffuse bounce of
// indirect irradiance (docs/lighting.md). Every texel is computed by one worker from its own
// sample set, with double sums in a fixed order: the same bytes for any thread count.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "light_internal.h"

namespace synmov {

using namespace light_detail;

namespace {

double cross2(glm::dvec2 a, glm::dvec2 b) {
  return a.x * b.y - a.y * b.x;
}

// Van der Corput radical inverse in base 2: the second coordinate of the Hammersley set.
double radical_inverse2(std::uint32_t k) {
  k = (k << 16) | (k >> 16);
  k = ((k & 0x00ff00ffu) << 8) | ((k & 0xff00ff00u) >> 8);
  k = ((k & 0x0f0f0f0fu) << 4) | ((k & 0xf0f0f0f0u) >> 4);
  k = ((k & 0x33333333u) << 2) | ((k & 0xccccccccu) >> 2);
  k = ((k & 0x55555555u) << 1) | ((k & 0xaaaaaaaau) >> 1);
  return double(k) * (1.0 / 4294967296.0);
}

double fract(double x) {
  return x - std::floor(x);
}

// The surface point of every texel of a chart: the texel centre in the plane when a triangle
// of the chart contains it (the first such triangle), else the nearest point of the chart's
// triangles (the first at the smallest distance). On the triangle, not lifted.
std::vector<glm::dvec3> texel_points(const ChartFrame& f, const LightmapChart& c, double ts) {
  const int W = c.width, H = c.height;
  std::vector<glm::dvec3> pts(std::size_t(W) * H);
  std::vector<char> done(pts.size(), 0);
  auto centre = [&](int i, int j) {
    return glm::dvec2(f.origin.x + (i + 0.5) * ts, f.origin.y + (j + 0.5) * ts);
  };
  for (const ChartTriangle& t : f.triangles) {
    const glm::dvec2 lo = glm::min(glm::min(t.q[0], t.q[1]), t.q[2]);
    const glm::dvec2 hi = glm::max(glm::max(t.q[0], t.q[1]), t.q[2]);
    const int i0 = std::max(0, int(std::floor((lo.x - f.origin.x) / ts - 0.5)));
    const int i1 = std::min(W - 1, int(std::ceil((hi.x - f.origin.x) / ts - 0.5)));
    const int j0 = std::max(0, int(std::floor((lo.y - f.origin.y) / ts - 0.5)));
    const int j1 = std::min(H - 1, int(std::ceil((hi.y - f.origin.y) / ts - 0.5)));
    const double area = cross2(t.q[1] - t.q[0], t.q[2] - t.q[0]);
    if (area == 0) continue;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const std::size_t k = std::size_t(j) * W + i;
        if (done[k]) continue;
        const glm::dvec2 x = centre(i, j);
        const double b1 = cross2(x - t.q[0], t.q[2] - t.q[0]) / area;
        const double b2 = cross2(t.q[1] - t.q[0], x - t.q[0]) / area;
        const double b0 = 1.0 - b1 - b2;
        if (b0 < 0 || b1 < 0 || b2 < 0) continue;
        pts[k] = (t.p[0] * b0 + t.p[1] * b1) + t.p[2] * b2;
        done[k] = 1;
      }
  }
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      const std::size_t k = std::size_t(j) * W + i;
      if (done[k]) continue;
      const glm::dvec2 x = centre(i, j);
      double best = std::numeric_limits<double>::infinity();
      for (const ChartTriangle& t : f.triangles)
        for (int e = 0; e < 3; ++e) {
          const glm::dvec2 a = t.q[e], b = t.q[(e + 1) % 3], ab = b - a;
          const double l2 = ab.x * ab.x + ab.y * ab.y;
          double s = l2 > 0 ? ((x.x - a.x) * ab.x + (x.y - a.y) * ab.y) / l2 : 0.0;
          s = std::clamp(s, 0.0, 1.0);
          const glm::dvec2 y = a + ab * s, dy = x - y;
          const double d2 = dy.x * dy.x + dy.y * dy.y;
          if (d2 < best) {
            best = d2;
            pts[k] = t.p[e] + (t.p[(e + 1) % 3] - t.p[e]) * s;
          }
        }
    }
  return pts;
}

// Whether a texel's lifted surface point lies inside a solid (under a wall, where floors and
// ceilings run to the wall's centre line; in a junction of wall pieces; under a pedestal).
// The static solids are closed and wound outwards and the room shells face into the rooms, so
// from open space every first hit is a front face; the point is enclosed when the first hit of
// any of the probes n, +u, -u, +v, -v (up to kMaxRayDistance) is a back face (the hit
// triangle's winding normal along the ray). Faces coincide inside junctions (a wall's end cap
// on the inner face of the wall it abuts, a ceiling on a wall's top), so a single probe may see
// either one of a coincident pair; the in-plane probes leave through the solid's side faces.
// Such a point is seen by no light and no camera: its texel gets no visible bit and no
// indirect. Otherwise its bounce rays would run inside the solid and reach the hidden parts of
// faces that pass into the junction, whose nearest texels are lit in a neighbouring room.
bool enclosed(const RayScene& rays, const ChartFrame& f, glm::dvec3 lifted) {
  const glm::dvec3 probes[5] = {f.n, f.u, -f.u, f.v, -f.v};
  for (const glm::dvec3& d : probes) {
    const auto hit = rays.intersect(lifted, d, kMaxRayDistance);
    if (!hit) continue;
    const glm::dvec3 a = rays.vertex(hit->triangle, 0), b = rays.vertex(hit->triangle, 1),
                     c = rays.vertex(hit->triangle, 2);
    const glm::dvec3 e1 = b - a, e2 = c - a;
    const glm::dvec3 w(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z,
                       e1.x * e2.y - e1.y * e2.x);
    if ((w.x * d.x + w.y * d.y) + w.z * d.z > 0) return true;
  }
  return false;
}

struct Row {
  int chart, j;
};

}  // namespace

void validate_bake_options(const BakeOptions& o) {
  if (!(o.texel_size >= kMinTexelSize && o.texel_size <= kMaxTexelSize))
    throw Error("light: texel_size must be in [" + std::to_string(kMinTexelSize) + ", " +
                std::to_string(kMaxTexelSize) + "] m (got " + std::to_string(o.texel_size) + ")");
  if (o.bounce_rays < 0 || o.bounce_rays > kMaxBounceRays)
    throw Error("light: bounce_rays must be in [0, " + std::to_string(kMaxBounceRays) + "] (got " +
                std::to_string(o.bounce_rays) + ")");
  if (o.threads < 1 || o.threads > kMaxBakeThreads)
    throw Error("light: threads must be in [1, " + std::to_string(kMaxBakeThreads) + "] (got " +
                std::to_string(o.threads) + ")");
}

StaticGeometry bake_static_light(const Scene& scene, const StaticGeometry& statics,
                                 const BakeOptions& options) {
  validate_bake_options(options);
  const double ts = options.texel_size;
  ChartLayout layout = build_chart_layout(statics, ts);
  StaticGeometry& g = layout.geometry;
  const std::size_t nc = g.charts.size();
  const RayScene rays(g);
  std::vector<int> owner_mesh;
  std::vector<std::uint32_t> owner_first;
  triangle_owners(g, owner_mesh, owner_first);
  const auto& lights = scene.lights;
  const int baked = std::min<int>(int(lights.size()), kMaxBakedLights);

  // Surface points, one chart per index.
  std::vector<std::vector<glm::dvec3>> points(nc);
  parallel_for(
      options.threads, nc,
      [&](std::size_t b, std::size_t e, int) {
        for (std::size_t c = b; c < e; ++c)
          points[c] = texel_points(layout.frames[c], g.charts[c], ts);
      },
      1);

  std::vector<Row> rows;
  for (std::size_t c = 0; c < nc; ++c)
    for (int j = 0; j < g.charts[c].height; ++j) rows.push_back({int(c), j});

  // Texels whose points lie inside a solid: no visible bit, no indirect (see enclosed()).
  std::vector<std::vector<char>> inside(nc);
  for (std::size_t c = 0; c < nc; ++c) inside[c].assign(points[c].size(), 0);
  parallel_for(
      options.threads, rows.size(),
      [&](std::size_t b, std::size_t e, int) {
        for (std::size_t r = b; r < e; ++r) {
          const int c = rows[r].chart;
          const ChartFrame& f = layout.frames[c];
          for (int i = 0; i < g.charts[c].width; ++i) {
            const std::size_t k = std::size_t(rows[r].j) * g.charts[c].width + i;
            inside[c][k] = enclosed(rays, f, points[c][k] + f.n * kSurfaceOffset) ? 1 : 0;
          }
        }
      },
      1);

  // Pass 1: visibility of lights 0..15.
  parallel_for(
      options.threads, rows.size(),
      [&](std::size_t b, std::size_t e, int) {
        for (std::size_t r = b; r < e; ++r) {
          const int c = rows[r].chart;
          LightmapChart& ch = g.charts[c];
          const glm::dvec3 n = layout.frames[c].n;
          for (int i = 0; i < ch.width; ++i) {
            const std::size_t k = std::size_t(rows[r].j) * ch.width + i;
            const glm::dvec3 p = points[c][k], lifted = p + n * kSurfaceOffset;
            std::uint16_t bits = 0;
            if (!inside[c][k])
              for (int l = 0; l < baked; ++l)
                if (within_radius(lights[l], p) && !rays.occluded(lifted, lights[l].position))
                  bits = std::uint16_t(bits | (1u << l));
            ch.visible[k] = bits;
          }
        }
      },
      1);
  for (LightmapChart& ch : g.charts) {
    ch.any_visible = 0;
    for (std::uint16_t b : ch.visible) ch.any_visible = std::uint16_t(ch.any_visible | b);
  }

  // Direct irradiance at a bounce hit: the per-light term at the hit, masked by the visibility
  // of the hit chart's nearest texel (lights beyond 16 are unmasked, as the renderers do).
  auto direct_at_hit = [&](std::uint32_t tri, glm::dvec3 h, glm::dvec3 hn) {
    const int m = owner_mesh[tri];
    const Mesh& mesh = g.meshes[m];
    const std::uint32_t f = owner_first[tri];
    const glm::dvec3 bc =
        barycentric(h, rays.vertex(tri, 0), rays.vertex(tri, 1), rays.vertex(tri, 2));
    const glm::dvec2 l0(mesh.lightmap[mesh.indices[f]]), l1(mesh.lightmap[mesh.indices[f + 1]]),
        l2(mesh.lightmap[mesh.indices[f + 2]]);
    const glm::dvec2 lm = (l0 * bc.x + l1 * bc.y) + l2 * bc.z;
    const LightmapChart& ch = g.charts[mesh.chart];
    const int i =
        std::clamp(int(std::floor(std::clamp(lm.x, -1.0, double(ch.width)))), 0, ch.width - 1);
    const int j =
        std::clamp(int(std::floor(std::clamp(lm.y, -1.0, double(ch.height)))), 0, ch.height - 1);
    const std::uint16_t bits = ch.visible[std::size_t(j) * ch.width + i];
    glm::dvec3 e(0.0);
    for (std::size_t l = 0; l < lights.size(); ++l) {
      if (l < std::size_t(kMaxBakedLights) && !((bits >> l) & 1u)) continue;
      e += light_term(lights[l], h, hn);
    }
    return glm::dvec3(g.materials[std::size_t(mesh.material)].albedo) * e;
  };

  // Pass 2: one bounce, a Hammersley set rotated per texel (Cranley-Patterson) by the texel's
  // own stream, so neighbouring texels do not share a noise pattern and no state crosses texels.
  const int nr = options.bounce_rays;
  if (nr > 0) {
    for (const Mesh& m : g.meshes)
      if (m.material < 0 || std::size_t(m.material) >= g.materials.size())
        throw Error("light: mesh '" + m.name + "' has material " + std::to_string(m.material) +
                    " beyond the " + std::to_string(g.materials.size()) + " materials");
    parallel_for(
        options.threads, rows.size(),
        [&](std::size_t b, std::size_t e, int) {
          for (std::size_t r = b; r < e; ++r) {
            const int c = rows[r].chart;
            LightmapChart& ch = g.charts[c];
            const ChartFrame& f = layout.frames[c];
            for (int i = 0; i < ch.width; ++i) {
              const std::size_t k = std::size_t(rows[r].j) * ch.width + i;
              if (inside[c][k]) continue;  // indirect stays 0
              const glm::dvec3 o = points[c][k] + f.n * kSurfaceOffset;
              RandomStream rs(kBakeSeed, (std::uint64_t(c) << 32) | std::uint64_t(k),
                              kLightBounceStream);
              const double ra = rs.uniform(), rb = rs.uniform();
              glm::dvec3 sum(0.0);
              for (int s = 0; s < nr; ++s) {
                const double a = fract((s + 0.5) / nr + ra),
                             bb = fract(radical_inverse2(std::uint32_t(s)) + rb);
                const glm::dvec3 d = cosine_direction(f.n, f.u, f.v, a, bb);
                const auto hit = rays.intersect(o, d, kMaxRayDistance);
                if (!hit) continue;
                const glm::dvec3 dh =
                    direct_at_hit(hit->triangle, o + d * hit->distance, hit->normal);
                if (getenv("DBG") && dh != glm::dvec3(0.0) &&
                    (c == 2 || c == 3 || c == 31 || c == 38)) {
                  const glm::dvec3 h = o + d * hit->distance;
                  fprintf(stderr,
                          "DBG chart %d texel %d,%d p=(%.4f %.4f %.4f) -> hit tri %u mesh %d (%s "
                          "chart) at (%.5f %.5f %.5f) dist %.4f n=(%g %g %g) E=%g\n",
                          c, i, rows[r].j, points[c][k].x, points[c][k].y, points[c][k].z,
                          hit->triangle, owner_mesh[hit->triangle],
                          g.meshes[owner_mesh[hit->triangle]].name.c_str(), h.x, h.y, h.z,
                          hit->distance, hit->normal.x, hit->normal.y, hit->normal.z, dh.x);
                }
                sum += dh;
              }
              ch.indirect[k] = glm::vec3(sum / double(nr));
            }
          }
        },
        1);
  }
  return std::move(layout.geometry);
}

ChartSample sample_chart(const LightmapChart& c, glm::vec2 lm) {
  ChartSample out;
  const float wm = float(c.width - 1), hm = float(c.height - 1);
  float s = lm.x - 0.5f, t = lm.y - 0.5f;
  s = (s > 0) ? s : 0.0f;
  s = (s < wm) ? s : wm;
  t = (t > 0) ? t : 0.0f;
  t = (t < hm) ? t : hm;
  const float fi = std::floor(s), fj = std::floor(t);
  const int i0 = int(fi), j0 = int(fj);
  const float fs = s - fi, ft = t - fj;
  const int i1 = std::min(i0 + 1, c.width - 1), j1 = std::min(j0 + 1, c.height - 1);
  const float w00 = (1 - fs) * (1 - ft), w10 = fs * (1 - ft), w01 = (1 - fs) * ft, w11 = fs * ft;
  const std::size_t t00 = std::size_t(j0) * c.width + i0, t10 = std::size_t(j0) * c.width + i1,
                    t01 = std::size_t(j1) * c.width + i0, t11 = std::size_t(j1) * c.width + i1;
  for (int l = 0; l < kMaxBakedLights; ++l) {
    const float b00 = float((c.visible[t00] >> l) & 1), b10 = float((c.visible[t10] >> l) & 1),
                b01 = float((c.visible[t01] >> l) & 1), b11 = float((c.visible[t11] >> l) & 1);
    out.visibility[std::size_t(l)] = ((b00 * w00 + b10 * w10) + b01 * w01) + b11 * w11;
  }
  for (int ch = 0; ch < 3; ++ch)
    out.indirect[ch] =
        ((c.indirect[t00][ch] * w00 + c.indirect[t10][ch] * w10) + c.indirect[t01][ch] * w01) +
        c.indirect[t11][ch] * w11;
  return out;
}

}  // namespace synmov
