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
//
// Then (when world/ and raster/ are built) the frames themselves: a World of the museum without
// people per texel size (and texel 0 = no bake, the light before the bake, as the baseline),
// the 4 cameras at 640x480 with the software renderer:
//  - frame time: draw list + RGB render, 1 render thread, median of SYNMOV_BENCH_RUNS (5)
//    runs after one warm-up, the worlds timed round-robin so that load drift on a shared
//    machine hits every row alike; ratio against the texel-0 row of the same run;
//  - error against a per-pixel ray-traced reference at every `--stride`-th (4) pixel in x and y:
//    the pixel-centre ray from the camera is cast into the static geometry (RayScene); at the
//    hit, the normal is the mesh's vertex normals interpolated barycentrically (what the
//    renderer interpolates; turned to face the camera), the albedo is the hit mesh's material
//    albedo, and reference = linear_to_srgb8(clamp(albedo x (ambient + direct_reference +
//    indirect_reference))) with `--ref-rays` (1024) bounce rays of a per-pixel stream (its own
//    Monte-Carlo noise is part of the error: 4096 rays lower the "> 2 levels" share of the
//    0.125 m row by about 2 points of the 11; mean and p99 barely move). The reference
//    does not depend on the texel size: it is computed once and compared with every row.
//    Excluded (counted): pixels showing nothing, textured materials (paintings: the texture
//    lookup is not light), and pixels where the rendered depth or object id disagrees with
//    the ray's hit (silhouettes: the rasterizer's snapped edge and the exact ray see
//    different surfaces). Error per pixel = max over RGB of |rendered - reference| in sRGB
//    levels ("signed": rendered minus reference, of the channel with the largest error).
//    Check of the machinery: the texel-0 frames against the same per-pixel formula with every
//    light unblocked and no bounce (what an unbaked renderer computes) must agree to about
//    one level (float against double).
//
// Usage: light_bench [--points N] [--indirect-points N] [--threads T] [--fine]
//                    [--stride S] [--ref-rays R] [--no-frames]
//   --fine adds 0.0625 m texels; --no-frames skips the frame part.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "bench_harness.h"
#include "synmov/light.h"
#ifdef SYNMOV_BENCH_WITH_WORLD
#include <memory>
#include <thread>

#include "synmov/raster.h"
#include "synmov/world.h"
#endif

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

#ifdef SYNMOV_BENCH_WITH_WORLD

constexpr int kFrameWidth = 640, kFrameHeight = 480;
// A rendered pixel shows the ray's hit when its depth is within this of the hit's depth
// (metres, plus a share of the depth): float interpolation of depth is good to ~1e-6 of it, a
// pixel whose snapped coverage took another surface is off by far more.
constexpr double kDepthMatchAbsolute = 0.01;
constexpr double kDepthMatchRelative = 1.0e-3;
// An sRGB error above this many levels counts as visible.
constexpr int kVisibleLevels = 2;

// A reference sample: the pixel-centre ray's hit and the ray-traced colour there.
struct RefPixel {
  int camera = 0, x = 0, y = 0;
  enum Kind : std::uint8_t { kNothing, kTextured, kSurface } kind = kNothing;
  double z = 0;               // hit depth along the optical axis, m
  std::uint16_t object = 0;   // hit mesh's object id
  std::uint8_t srgb[3] = {};  // reference colour
  std::uint8_t open[3] = {};  // every light unblocked, no bounce: what texel 0 renders
};

// docs/shading.md's per-light term in double, unoccluded (the light before the bake).
glm::dvec3 open_light(const Scene& scene, glm::dvec3 p, glm::dvec3 n) {
  glm::dvec3 e(0.0);
  for (const PointLight& l : scene.lights) {
    const glm::dvec3 v = glm::dvec3(l.position) - p;
    const double d = glm::length(v);
    const double cosine = std::max(0.0, glm::dot(n, v / d));
    const double denom = double(l.constant) + double(l.linear) * d + double(l.quadratic) * d * d;
    const double r2 = d * d / (l.radius * l.radius);
    const double f = std::max(0.0, 1.0 - r2 * r2);
    e += glm::dvec3(l.intensity) * (cosine / denom * f * f);
  }
  return e;
}

// Barycentric weights of p (on the triangle's plane) in triangle a, b, c.
glm::dvec3 barycentric(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
  const glm::dvec3 e0 = b - a, e1 = c - a, ep = p - a;
  const double d00 = glm::dot(e0, e0), d01 = glm::dot(e0, e1), d11 = glm::dot(e1, e1);
  const double d20 = glm::dot(ep, e0), d21 = glm::dot(ep, e1);
  const double den = d00 * d11 - d01 * d01;
  const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  return {1 - v - w, v, w};
}

// The ray-traced colour of every stride-th pixel of every camera. `L` holds the unbaked
// statics: direct_reference and indirect_reference cast exact rays and never read charts.
std::vector<RefPixel> reference_pixels(const Scene& scene, const LightBakeScene& L,
                                       const std::vector<Camera>& cams, int stride, int rays,
                                       int threads) {
  const StaticGeometry& g = L.geometry();
  std::vector<std::uint32_t> first;  // ray-scene triangle -> first index in its mesh
  for (const Mesh& m : g.meshes)
    for (std::size_t k = 0; k + 2 < m.indices.size(); k += 3) first.push_back(std::uint32_t(k));
  if (first.size() != L.rays().triangle_count()) {
    std::fprintf(stderr, "light_bench: ray scene has %zu triangles, meshes %zu\n",
                 L.rays().triangle_count(), first.size());
    std::exit(1);
  }
  std::vector<RefPixel> px;
  for (std::size_t c = 0; c < cams.size(); ++c)
    for (int y = stride / 2; y < kFrameHeight; y += stride)
      for (int x = stride / 2; x < kFrameWidth; x += stride) {
        RefPixel r;
        r.camera = int(c), r.x = x, r.y = y;
        px.push_back(r);
      }
  const glm::dvec3 ambient(scene.ambient);
  parallel_for(
      threads, px.size(),
      [&](std::size_t b, std::size_t e, int) {
        for (std::size_t i = b; i < e; ++i) {
          RefPixel& r = px[i];
          const Camera& cam = cams[std::size_t(r.camera)];
          const glm::dvec3 o = cam.centre();
          const glm::dvec3 d = glm::normalize(back_project(cam, r.x, r.y, 1.0) - o);
          const auto hit = L.rays().intersect(o, d, kMaxRayDistance);
          if (!hit) continue;
          const int mi = L.triangle_mesh(hit->triangle);
          const Mesh& m = g.meshes[std::size_t(mi)];
          const Material& mat = g.materials.at(std::size_t(m.material));
          const glm::dvec3 p = o + d * hit->distance;
          r.z = cam.to_camera(p).z;
          r.object = m.object_id;
          if (mat.texture >= 0) {
            r.kind = RefPixel::kTextured;
            continue;
          }
          r.kind = RefPixel::kSurface;
          // The renderer's normal: vertex normals interpolated, facing the camera.
          const std::uint32_t t = hit->triangle, k = first[t];
          const glm::dvec3 bc =
              barycentric(p, L.rays().vertex(t, 0), L.rays().vertex(t, 1), L.rays().vertex(t, 2));
          glm::dvec3 n = glm::dvec3(m.normals[m.indices[k]]) * bc.x +
                         glm::dvec3(m.normals[m.indices[k + 1]]) * bc.y +
                         glm::dvec3(m.normals[m.indices[k + 2]]) * bc.z;
          n = glm::normalize(n);
          if (glm::dot(n, d) > 0) n = -n;
          const std::uint64_t seed = 0x7e5f00000000ull ^ (std::uint64_t(r.camera) << 24) ^
                                     (std::uint64_t(r.y) << 12) ^ std::uint64_t(r.x);
          const glm::dvec3 irr =
              ambient + L.direct_reference(p, n) + L.indirect_reference(p, n, rays, seed);
          const glm::dvec3 col = glm::dvec3(mat.albedo) * irr;
          const glm::dvec3 open = glm::dvec3(mat.albedo) * (ambient + open_light(scene, p, n));
          for (int ch = 0; ch < 3; ++ch) {
            r.srgb[ch] = linear_to_srgb8(float(std::clamp(col[ch], 0.0, 1.0)));
            r.open[ch] = linear_to_srgb8(float(std::clamp(open[ch], 0.0, 1.0)));
          }
        }
      },
      16);
  return px;
}

struct ErrorStats {
  double mean = 0, signed_mean = 0, over = 0;  // levels, levels, share
  int p99 = 0, max = 0;
  long compared = 0, nothing = 0, textured = 0, mismatch = 0;
  std::map<std::uint16_t, long> over_by_object;  // pixels > kVisibleLevels off, per object id
};

// Errors of `fb` (camera `camera`) against the reference (`open`: against the unblocked,
// bounce-free formula instead, the check of the texel-0 frames).
void add_errors(const std::vector<RefPixel>& ref, int camera, const FrameBuffers& fb, bool open,
                std::vector<int>& err, std::vector<int>& sgn, ErrorStats& s) {
  for (const RefPixel& r : ref) {
    if (r.camera != camera) continue;
    const float z = fb.depth.at(r.x, r.y);
    if (r.kind == RefPixel::kNothing) {
      if (std::isfinite(z))
        ++s.mismatch;
      else
        ++s.nothing;
      continue;
    }
    if (r.kind == RefPixel::kTextured) {
      ++s.textured;
      continue;
    }
    if (!std::isfinite(z) ||
        std::abs(double(z) - r.z) > kDepthMatchAbsolute + kDepthMatchRelative * r.z ||
        fb.object.at(r.x, r.y) != r.object) {
      ++s.mismatch;
      continue;
    }
    int e = 0, es = 0;
    for (int ch = 0; ch < 3; ++ch) {
      const int dv = int(fb.rgb.at(r.x, r.y, ch)) - int(open ? r.open[ch] : r.srgb[ch]);
      if (std::abs(dv) > e) e = std::abs(dv), es = dv;
    }
    err.push_back(e);
    sgn.push_back(es);
    if (e > kVisibleLevels) ++s.over_by_object[r.object];
  }
}

ErrorStats finish_errors(std::vector<int> err, const std::vector<int>& sgn, ErrorStats s) {
  s.compared = long(err.size());
  if (err.empty()) return s;
  double sum = 0, ssum = 0;
  long over = 0;
  for (std::size_t i = 0; i < err.size(); ++i) {
    sum += err[i];
    ssum += sgn[i];
    over += err[i] > kVisibleLevels;
  }
  s.mean = sum / double(err.size());
  s.signed_mean = ssum / double(err.size());
  s.over = double(over) / double(err.size());
  std::sort(err.begin(), err.end());
  s.p99 = err[std::min(err.size() - 1, err.size() * 99 / 100)];
  s.max = err.back();
  return s;
}

// Frame time and error against the ray-traced reference, per texel size (0 = no bake).
void frame_benchmark(const Scene& scene, const std::vector<double>& sizes, int threads, int stride,
                     int ref_rays) {
  const int runs = bench::runs_from_env(5);
  std::vector<Camera> cams;
  for (const Camera& c : scene.cameras) cams.push_back(c.resized(kFrameWidth, kFrameHeight));

  bench::print_header(
      "museum frames (no people): frame time and error against a ray-traced "
      "reference");
  std::printf(
      "%zu cameras at %dx%d, software renderer, RGB, 1 render thread, median of %d runs "
      "(1 warm-up), worlds timed round-robin\n",
      cams.size(), kFrameWidth, kFrameHeight, runs);

  auto t0 = std::chrono::steady_clock::now();
  const LightBakeScene ref_scene(scene, build_static_geometry(scene));
  const std::vector<RefPixel> ref =
      reference_pixels(scene, ref_scene, cams, stride, ref_rays, threads);
  const double ref_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "reference: every %d-th pixel in x and y (%zu samples over the cameras), %d bounce "
      "rays each, %.1f s on %d threads\n",
      stride, ref.size(), ref_rays, ref_s, threads);
  std::fflush(stdout);

  struct Row {
    double texel;
    std::unique_ptr<World> world;
    double build_s;
    FrameContent content;
    std::vector<std::vector<double>> ms;  // per camera, per run
  };
  std::vector<Row> rows;
  std::vector<double> all = {0.0};
  all.insert(all.end(), sizes.begin(), sizes.end());
  for (double t : all) {
    WorldOptions wo;
    wo.people = false;
    wo.threads = threads;
    wo.texel_size = t;
    wo.bake_cache = "";
    const auto w0 = std::chrono::steady_clock::now();
    Row r{t, std::make_unique<World>(scene, wo), 0, {}, {}};
    r.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    r.content = r.world->people_at(0);
    r.ms.resize(cams.size());
    rows.push_back(std::move(r));
  }

  const std::unique_ptr<Renderer> sw = make_software_renderer();
  RenderOptions rgb;
  rgb.channels = kChannelRgb;
  rgb.threads = 1;
  for (int run = -1; run < runs; ++run)
    for (Row& r : rows)
      for (std::size_t c = 0; c < cams.size(); ++c) {
        const auto a = std::chrono::steady_clock::now();
        const FrameBuffers fb = r.world->render(*sw, r.content, cams[c], rgb);
        const auto b = std::chrono::steady_clock::now();
        if (run >= 0) r.ms[c].push_back(std::chrono::duration<double, std::milli>(b - a).count());
      }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };

  RenderOptions check;
  check.channels = kChannelRgb | kChannelDepth | kChannelObject;
  check.threads = threads;
  std::printf("%8s %8s %9s %7s | %8s %8s %5s %5s %8s | %8s %8s %8s %8s\n", "texel m", "world s",
              "ms/frame", "ratio", "mean lv", "signed", "p99", "max", "> 2 lv", "compared",
              "nothing", "textured", "edge");
  double base_ms = 0;
  std::vector<int> open_err, open_sgn;
  std::map<std::uint16_t, long> finest_over;
  ErrorStats open_s;
  std::vector<std::vector<double>> cam_ms(rows.size());
  std::vector<std::vector<double>> cam_err(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    Row& r = rows[i];
    double ms = 0;
    for (std::size_t c = 0; c < cams.size(); ++c) {
      cam_ms[i].push_back(median(r.ms[c]));
      ms += cam_ms[i].back();
    }
    ms /= double(cams.size());
    if (i == 0) base_ms = ms;
    std::vector<int> err, sgn;
    ErrorStats s;
    for (std::size_t c = 0; c < cams.size(); ++c) {
      const std::size_t before = err.size();
      const FrameBuffers fb = r.world->render(*sw, r.content, cams[c], check);
      add_errors(ref, int(c), fb, false, err, sgn, s);
      if (r.texel == 0.0) add_errors(ref, int(c), fb, true, open_err, open_sgn, open_s);
      double sum = 0;
      for (std::size_t k = before; k < err.size(); ++k) sum += err[k];
      cam_err[i].push_back(err.size() > before ? sum / double(err.size() - before) : 0.0);
    }
    s = finish_errors(std::move(err), sgn, s);
    if (i + 1 == rows.size()) finest_over = s.over_by_object;
    std::printf("%8.4f %8.2f %9.2f %7.2f | %8.2f %+8.2f %5d %5d %7.2f%% | %8ld %8ld %8ld %8ld\n",
                r.texel, r.build_s, ms, ms / base_ms, s.mean, s.signed_mean, s.p99, s.max,
                100.0 * s.over, s.compared, s.nothing, s.textured, s.mismatch);
    std::fflush(stdout);
  }
  {
    // Where the finest bake is still visibly off: the objects with the most such pixels.
    std::vector<std::pair<long, std::uint16_t>> worst;
    for (const auto& [id, n] : finest_over) worst.push_back({n, id});
    std::sort(worst.rbegin(), worst.rend());
    std::printf("texel %.4f, pixels > %d levels off by object:", sizes.empty() ? 0.0 : sizes.back(),
                kVisibleLevels);
    const auto& names = rows.front().world->statics().object_names;
    for (std::size_t k = 0; k < std::min<std::size_t>(worst.size(), 8); ++k) {
      const auto it = names.find(worst[k].second);
      std::printf(" %s %ld;", it == names.end() ? "?" : it->second.c_str(), worst[k].first);
    }
    std::printf("\n");
  }
  open_s = finish_errors(std::move(open_err), open_sgn, open_s);
  std::printf(
      "check of the pixel matching, normals and albedos: texel-0 frames against the "
      "reference formula with every light unblocked and no bounce (what they compute, "
      "in double): mean %.3f levels, max %d, > %d levels %.3f%% (%ld pixels)\n",
      open_s.mean, open_s.max, kVisibleLevels, 100.0 * open_s.over, open_s.compared);
  std::printf("per camera: ms/frame (mean error in levels)\n");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::printf("  texel %6.4f:", rows[i].texel);
    for (std::size_t c = 0; c < cams.size(); ++c)
      std::printf("  %s %6.2f (%5.2f)", cams[c].id.c_str(), cam_ms[i][c], cam_err[i][c]);
    std::printf("\n");
  }
}

#endif  // SYNMOV_BENCH_WITH_WORLD
}  // namespace

int main(int argc, char** argv) {
  int points = 20000, ind_points = 200, threads = 2, ind_rays = 1024, stride = 4, ref_rays = 1024;
  bool fine = false, frames = true;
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
    else if (a == "--stride" && i + 1 < argc)
      stride = std::max(1, std::atoi(argv[++i]));
    else if (a == "--ref-rays" && i + 1 < argc)
      ref_rays = std::max(0, std::atoi(argv[++i]));
    else if (a == "--no-frames")
      frames = false;
    else {
      std::fprintf(stderr,
                   "usage: light_bench [--points N] [--indirect-points N] [--threads T] [--fine] "
                   "[--stride S] [--ref-rays R] [--no-frames]\n");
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
#ifdef SYNMOV_BENCH_WITH_WORLD
  if (frames) frame_benchmark(scene, sizes, threads, stride, ref_rays);
#else
  if (frames)
    std::printf("frame time and frame error: not measured (built without world/ or raster/)\n");
#endif
  return 0;
}
