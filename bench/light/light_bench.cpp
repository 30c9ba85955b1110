// Static light bake on the built-in museum: for each texel size, the bake time, the number of
// charts and texels, and the error of what the renderers get from the charts against a
// per-point ray-traced reference:
//  - direct: the visibility-weighted irradiance of docs/shading.md (V[l] = bilinear baked
//    visibility, the rest in double) against the same formula with an exact visibility ray per
//    light at the point, at `--points` (20 000) random points, area-weighted over every static
//    triangle (including hidden ones such as floor under walls and exterior faces);
//  - indirect: the bilinear baked bounce against 1024 independent rays at the exact point with
//    exact visibility at each hit, at 200 points.
// Errors are linear irradiance (max over RGB), the share of points with an error above 1/255
// ("edge": the part of those within 1.5 texels of their chart's border; "lit pts": points
// where the reference or the bake is non-zero).
// Frame time with the baked charts needs a renderer that samples them: see frame_time_hook.
//
// Usage: light_bench [--points N] [--indirect-points N] [--threads T] [--fine]
//   --fine adds 0.0625 m texels.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_harness.h"
#include "synmov/light.h"

using namespace synmov;

namespace {

struct SurfacePoint {
  int chart;
  glm::vec2 lm;
  glm::dvec3 p, n;
};

// Area-weighted random points on the baked meshes' triangles (fixed stream: the same points
// for every texel size, up to the float rounding of the split meshes, which is the same).
std::vector<SurfacePoint> sample_points(const StaticGeometry& g, int count, std::uint64_t seed) {
  struct Tri {
    int mesh;
    std::size_t first;
    double area;
  };
  std::vector<Tri> tris;
  std::vector<double> cum;
  double total = 0;
  for (std::size_t m = 0; m < g.meshes.size(); ++m) {
    const Mesh& mesh = g.meshes[m];
    for (std::size_t k = 0; k + 2 < mesh.indices.size(); k += 3) {
      const glm::dvec3 a(mesh.positions[mesh.indices[k]]), b(mesh.positions[mesh.indices[k + 1]]),
          c(mesh.positions[mesh.indices[k + 2]]);
      const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
      tris.push_back({int(m), k, area});
      total += area;
      cum.push_back(total);
    }
  }
  RandomStream rs(seed, 0, 1);
  std::vector<SurfacePoint> out;
  for (int i = 0; i < count; ++i) {
    const double x = rs.uniform() * total;
    const std::size_t t = std::size_t(std::lower_bound(cum.begin(), cum.end(), x) - cum.begin());
    const Tri& tr = tris[std::min(t, tris.size() - 1)];
    const Mesh& mesh = g.meshes[std::size_t(tr.mesh)];
    double u = rs.uniform(), v = rs.uniform();
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const std::uint32_t i0 = mesh.indices[tr.first], i1 = mesh.indices[tr.first + 1],
                        i2 = mesh.indices[tr.first + 2];
    const glm::dvec3 a(mesh.positions[i0]), b(mesh.positions[i1]), c(mesh.positions[i2]);
    SurfacePoint s;
    s.chart = mesh.chart;
    s.p = a * (1 - u - v) + b * u + c * v;
    s.n = glm::normalize(glm::cross(b - a, c - a));
    const glm::dvec2 lm = glm::dvec2(mesh.lightmap[i0]) * (1 - u - v) +
                          glm::dvec2(mesh.lightmap[i1]) * u + glm::dvec2(mesh.lightmap[i2]) * v;
    s.lm = glm::vec2(lm);
    out.push_back(s);
  }
  return out;
}

double max_abs(glm::dvec3 d) {
  return std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
}

// HOOK: frame time of a museum frame rendered with the baked charts (raster and GL), to be
// filled in once the renderers sample DrawList::charts (docs/shading.md). On this branch the
// renderers are being changed in parallel, so the figure is not measured here.
bool frame_time_hook(const Scene&, const StaticGeometry&, double& ms_without, double& ms_with) {
  ms_without = ms_with = 0;
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  int points = 20000, ind_points = 200, threads = 2, ind_rays = 1024;
  bool fine = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--points" && i + 1 < argc)
      points = std::atoi(argv[++i]);
    else if (a == "--indirect-points" && i + 1 < argc)
      ind_points = std::atoi(argv[++i]);
    else if (a == "--threads" && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (a == "--fine")
      fine = true;
    else {
      std::fprintf(
          stderr, "usage: light_bench [--points N] [--indirect-points N] [--threads T] [--fine]\n");
      return 2;
    }
  }
  const Scene scene = builtin_museum();
  const StaticGeometry statics = build_static_geometry(scene);
  std::vector<double> sizes = {0.5, 0.25, 0.125};
  if (fine) sizes.push_back(0.0625);

  bench::print_header("static light bake, built-in museum");
  std::printf("%zu static meshes, %zu lights; bake: %d bounce rays per texel, %d threads\n",
              statics.meshes.size(), scene.lights.size(), BakeOptions{}.bounce_rays, threads);
  std::printf("direct: %d points; indirect: %d points x %d reference rays\n", points, ind_points,
              ind_rays);
  std::printf("%8s %7s %9s %9s %9s | %10s %10s %8s %6s %7s | %10s %10s %9s\n", "texel m", "charts",
              "texels", "direct s", "bake s", "dir mean", "dir max", ">1/255", "edge", "lit pts",
              "ind mean", "ind max", "ind rel");
  for (double ts : sizes) {
    BakeOptions o;
    o.texel_size = ts;
    o.threads = threads;
    BakeOptions od = o;
    od.bounce_rays = 0;
    auto t0 = std::chrono::steady_clock::now();
    const StaticGeometry direct_only = bake_static_light(scene, statics, od);
    auto t1 = std::chrono::steady_clock::now();
    StaticGeometry baked = bake_static_light(scene, statics, o);
    auto t2 = std::chrono::steady_clock::now();
    const double direct_s = std::chrono::duration<double>(t1 - t0).count();
    const double bake_s = std::chrono::duration<double>(t2 - t1).count();
    std::size_t texels = 0;
    for (const LightmapChart& c : baked.charts) texels += c.visible.size();
    const std::size_t charts = baked.charts.size();
    const LightBakeScene L(scene, std::move(baked));

    double sum = 0, mx = 0;
    int over = 0, lit = 0, over_edge = 0;
    for (const SurfacePoint& s : sample_points(L.geometry(), points, 0x1b3d)) {
      const glm::dvec3 ref = L.direct_reference(s.p, s.n);
      const glm::dvec3 got = L.direct_baked(s.chart, s.lm, s.p, s.n);
      const double e = max_abs(got - ref);
      sum += e;
      mx = std::max(mx, e);
      over += e > 1.0 / 255.0;
      // Within 1.5 texels of its chart's border: where bilinear sampling reaches texels whose
      // points were clamped or lie under a wall.
      const LightmapChart& ch = L.geometry().charts[std::size_t(s.chart)];
      const bool edge = s.lm.x < 2.0f || s.lm.y < 2.0f || s.lm.x > float(ch.width) - 2.0f ||
                        s.lm.y > float(ch.height) - 2.0f;
      over_edge += e > 1.0 / 255.0 && edge;
      lit += max_abs(ref) > 0 || max_abs(got) > 0;
    }
    double isum = 0, imx = 0, irel = 0;
    int irel_n = 0;
    for (const SurfacePoint& s : sample_points(L.geometry(), ind_points, 0x2c4e)) {
      const glm::dvec3 ref = L.indirect_reference(s.p, s.n, ind_rays, 11);
      const glm::dvec3 got(sample_chart(L.geometry().charts[std::size_t(s.chart)], s.lm).indirect);
      const double e = max_abs(got - ref);
      isum += e;
      imx = std::max(imx, e);
      if (max_abs(ref) > 1e-3) irel += e / max_abs(ref), ++irel_n;
    }
    std::printf(
        "%8.4f %7zu %9zu %9.2f %9.2f | %10.2e %10.2e %7.2f%% %5.0f%% %7d | %10.2e %10.2e %8.1f%%\n",
        ts, charts, texels, direct_s, bake_s, sum / points, mx, 100.0 * over / points,
        over ? 100.0 * over_edge / over : 0.0, lit, isum / ind_points, imx,
        irel_n ? 100.0 * irel / irel_n : 0.0);
    std::fflush(stdout);
  }
  double a = 0, b = 0;
  if (!frame_time_hook(scene, statics, a, b))
    std::printf(
        "frame time with charts: not measured (frame_time_hook: renderers not yet "
        "sampling the charts on this branch)\n");
  return 0;
}
