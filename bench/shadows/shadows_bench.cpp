// Shadow volumes: frame time with and without shadows in both backends (640x480, 50k static
// triangles, up to 30 casters of 960 triangles, up to 4 shadowing lights), the cost per light
// and per caster, the software/GL ratio, the CPU cost of building the volumes and of the
// shadow-instance ray casts, and the agreement of the stencil mask with exact ray casts.
// llvmpipe takes its thread count once per process: the GL figures use `--gl-threads` (2).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "bench_harness.h"
#include "synmov/lib.h"
#include "synmov/raster.h"
#ifdef SYNMOV_BENCH_WITH_GL
#include "synmov/gl_backend.h"
#endif

using namespace synmov;

namespace {

// Planar grid of nu x nv quads (2 nu nv triangles).
Mesh grid(const std::string& name, glm::dvec3 o, glm::dvec3 u, glm::dvec3 v, int nu, int nv,
          std::uint16_t object) {
  Mesh m;
  m.name = name;
  m.object_id = object;
  const glm::vec3 n(glm::normalize(glm::cross(u, v)));
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      m.positions.push_back(glm::vec3(o + (double(i) / nu) * u + (double(j) / nv) * v));
      m.normals.push_back(n);
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const std::uint32_t p = j * (nu + 1) + i, q = p + 1, r = p + nu + 2, s = p + nu + 1;
      m.indices.insert(m.indices.end(), {p, q, r, p, r, s});
    }
  return m;
}

// Closed UV sphere: 17 stacks x 30 slices = 960 triangles, single pole vertices.
Mesh sphere(const std::string& name, glm::dvec3 c, double radius, std::uint16_t instance) {
  constexpr int kStacks = 17, kSlices = 30;
  const double pi = 3.14159265358979323846;
  Mesh m;
  m.name = name;
  m.instance_id = instance;
  auto add = [&](glm::dvec3 dir) {
    m.positions.push_back(glm::vec3(c + radius * dir));
    m.normals.push_back(glm::vec3(dir));
  };
  add({0, 0, 1});
  for (int i = 1; i < kStacks; ++i) {
    const double th = pi * i / kStacks;
    for (int j = 0; j < kSlices; ++j) {
      const double ph = 2 * pi * j / kSlices;
      add({std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)});
    }
  }
  add({0, 0, -1});
  const std::uint32_t south = std::uint32_t(m.positions.size() - 1);
  auto ring = [&](int i, int j) { return std::uint32_t(1 + (i - 1) * kSlices + j % kSlices); };
  for (int j = 0; j < kSlices; ++j)
    m.indices.insert(m.indices.end(), {0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i + 1 < kStacks; ++i)
    for (int j = 0; j < kSlices; ++j) {
      const std::uint32_t a = ring(i, j), b = ring(i, j + 1), cc = ring(i + 1, j + 1),
                          d = ring(i + 1, j);
      m.indices.insert(m.indices.end(), {a, d, cc, a, cc, b});
    }
  for (int j = 0; j < kSlices; ++j)
    m.indices.insert(m.indices.end(), {south, ring(kStacks - 1, j + 1), ring(kStacks - 1, j)});
  return m;
}

struct Bench {
  Scene scene;
  StaticGeometry statics;
  std::vector<Mesh> casters;
  std::vector<Material> materials{Material{glm::vec3(0.7f, 0.6f, 0.5f), -1}};
  Camera camera;
};

Bench make_bench(int n_casters, int n_lights) {
  Bench b;
  b.scene.ambient = glm::vec3(0.05f);
  b.statics.materials.push_back(Material{glm::vec3(0.6f), -1});
  // 25 000 + 25 000 static triangles.
  b.statics.meshes.push_back(grid("floor", {-10, -4, 0}, {20, 0, 0}, {0, 16, 0}, 125, 100, 1));
  b.statics.meshes.push_back(grid("wall", {-10, 12, 0}, {20, 0, 0}, {0, 0, 6}, 125, 100, 2));
  RandomStream rs(20261214, 77, 0);
  for (int i = 0; i < n_casters; ++i) {
    const glm::dvec3 c{rs.uniform(-4, 4), rs.uniform(0, 8), rs.uniform(0.3, 1.6)};
    b.casters.push_back(sphere("caster" + std::to_string(i), c, 0.3, std::uint16_t(i + 1)));
  }
  const glm::dvec3 at[4] = {{-3, 1, 3.5}, {3, 2, 3.2}, {0, 6, 3.8}, {-2, 8, 3.0}};
  const glm::vec3 col[4] = {{6, 3, 2}, {2, 6, 3}, {3, 2, 6}, {4, 4, 4}};
  for (int l = 0; l < n_lights; ++l) {
    PointLight pl;
    pl.position = at[l];
    pl.intensity = col[l];
    pl.linear = 0.05f;
    pl.quadratic = 0.1f;
    b.scene.lights.push_back(pl);
  }
  b.camera.width = 640;
  b.camera.height = 480;
  b.camera.fx = b.camera.fy = 520;
  b.camera.cx = 319.5;
  b.camera.cy = 239.5;
  b.camera.look_at({0, -5, 3}, {0, 4, 0.5});
  return b;
}

struct Case {
  double off_ms = 0, on_ms = 0, build_ms = 0;
  ShadowStats stats;
};

Case run_case(Renderer& r, int threads, int n_casters, int n_lights, int runs) {
  Bench b = make_bench(n_casters, n_lights);
  DrawList list = make_draw_list(b.scene, b.statics, b.casters, b.materials, b.camera);
  RenderOptions o;
  o.channels = kChannelRgb;
  o.threads = threads;
  Case c;
  c.off_ms = bench::time_runs([&] { r.render(list, o); }, runs).median_ms;
  ShadowVolumes sv;
  c.build_ms =
      bench::time_runs([&] { sv = build_shadow_volumes(b.casters, list.lights, b.camera); }, runs)
          .median_ms;
  list.shadows = &sv;
  c.on_ms = bench::time_runs([&] { r.render(list, o); }, runs).median_ms;
  c.stats = sv.stats;
  return c;
}

// Baseline for the shadow-instance channel: the straightforward per-pixel ray cast that
// finish_shadow_channels used before (ray_cast_shadow restricted to the pixel's blocked lights:
// every drawn caster in order, strict "nearer" so the first hit wins ties). The library's
// result must equal it bit for bit.
Image<std::uint16_t> ref_shadow_instance(const ShadowVolumes& sv, const Image<float>& depth,
                                         const Image<std::uint16_t>& mask) {
  Image<std::uint16_t> out(depth.width, depth.height, 1, 0);
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const std::uint16_t m = mask.at(x, y);
      const float z = depth.at(x, y);
      if (m == 0 || !std::isfinite(z)) continue;
      std::uint16_t id = 0;
      ray_cast_shadow(sv, back_project(sv.camera, x, y, z), &id, m);
      out.at(x, y) = id;
    }
  return out;
}

// --dump-disagreements: every (pixel, light) pair of the agreement scene where the stencil and
// the ray cast differ with the segment farther than `band` from every silhouette edge, with
// the surface point, the ray, and every triangle the segment crosses (including those within
// kShadowRayOffset of the point, which the ray cast ignores).
void dump_disagreements(const ShadowVolumes& sv, const FrameBuffers& fb, double band) {
  const int n = std::min<int>(int(sv.lights.size()), kMaxShadowLights);
  for (int y = 0; y < fb.depth.height; ++y)
    for (int x = 0; x < fb.depth.width; ++x) {
      const float z = fb.depth.at(x, y);
      if (!std::isfinite(z)) continue;
      const glm::dvec3 p = back_project(sv.camera, x, y, z);
      const std::uint16_t ray = ray_cast_shadow(sv, p);
      const std::uint16_t st = fb.shadow_stencil.at(x, y);
      for (int li = 0; li < n; ++li) {
        if (((ray ^ st) >> li & 1u) == 0) continue;
        const glm::dvec3 L(sv.lights[li].position);
        double dmin = std::numeric_limits<double>::infinity();
        for (const auto& e : sv.silhouettes[li]) {
          // Closest distance of segment p-L to the edge, sampled finely (diagnostic only).
          for (int k = 0; k <= 200; ++k) {
            const glm::dvec3 q = e[0] + (e[1] - e[0]) * (k / 200.0);
            const glm::dvec3 d = L - p;
            const double s = std::clamp(glm::dot(q - p, d) / glm::dot(d, d), 0.0, 1.0);
            dmin = std::min(dmin, glm::length(p + d * s - q));
          }
        }
        const bool far = dmin > band;
        std::printf(
            "%s pixel (%d, %d) light %d: surface instance %u, depth %.6f m, p (%.6f, %.6f, "
            "%.6f), L (%.3f, %.3f, %.3f), stencil %s, ray %s, nearest silhouette edge %.2f mm\n",
            far ? "FAR " : "near", x, y, li, unsigned(fb.instance.at(x, y)), double(z), p.x, p.y,
            p.z, L.x, L.y, L.z, (st >> li & 1u) ? "shadow" : "lit",
            (ray >> li & 1u) ? "shadow" : "lit", dmin * 1000.0);
        if (!far) continue;
        const glm::dvec3 d = L - p;
        const double len = glm::length(d);
        for (const std::uint32_t ci : sv.drawn[li]) {
          const ShadowCaster& c = sv.casters[ci];
          for (std::size_t t = 0; t < c.indices.size() / 3; ++t) {
            const glm::dvec3 a = c.positions[c.indices[3 * t]],
                             b = c.positions[c.indices[3 * t + 1]],
                             cc = c.positions[c.indices[3 * t + 2]];
            const double s = segment_triangle(p, d, a, b, cc);
            const glm::dvec3 nrm = glm::normalize(glm::cross(b - a, cc - a));
            const double plane = glm::dot(p - a, nrm);
            if (std::isfinite(s) && s > -1e-3 && s < 1.0)
              std::printf(
                  "     crosses caster %u triangle %zu at %.4f mm from p (light-facing %d, "
                  "cos to light %.5f), p is %.4f mm off its plane\n",
                  unsigned(c.instance_id), t, s * len * 1000.0, glm::dot(nrm, L - a) > 0.0,
                  glm::dot(nrm, d / len), plane * 1000.0);
          }
        }
      }
    }
}

}  // namespace

int main(int argc, char** argv) {
  int gl_threads = 2;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--gl-threads") gl_threads = std::atoi(argv[i + 1]);
  const int runs = bench::runs_from_env(5);
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--dump-disagreements") {
      Bench b = make_bench(30, 4);
      DrawList list = make_draw_list(b.scene, b.statics, b.casters, b.materials, b.camera);
      const ShadowVolumes sv = build_shadow_volumes(b.casters, list.lights, b.camera);
      list.shadows = &sv;
      RenderOptions o;
      o.channels = kChannelDepth | kChannelInstance | kChannelShadow;
      o.threads = 2;
      dump_disagreements(sv, make_software_renderer()->render(list, o), 0.01);
      return 0;
    }
  auto sw = make_software_renderer();
#ifdef SYNMOV_BENCH_WITH_GL
  auto gl = make_gl_renderer(gl_threads);
#endif
  bench::print_header("shadows: 640x480, 50k static triangles, spheres of 960 triangles, RGB");
  std::printf("%-9s %-7s %-7s %8s %8s %8s %8s %7s %9s\n", "backend", "threads", "lights", "casters",
              "off_ms", "on_ms", "shadow", "build", "volumes");
  struct Row {
    int lights, casters;
  };
  const Row rows[] = {{1, 30}, {2, 30}, {4, 30}, {4, 10}, {4, 20}};
  double sw2_full = 0, gl_full = 0, sw1_full = 0;
  for (const Row& row : rows) {
    for (int t : {1, 2}) {
      const Case c = run_case(*sw, t, row.casters, row.lights, runs);
      std::printf("%-9s %-7d %-7d %8d %8.2f %8.2f %8.2f %7.2f %9d\n", "software", t, row.lights,
                  row.casters, c.off_ms, c.on_ms, c.on_ms - c.off_ms, c.build_ms,
                  c.stats.volumes_drawn);
      if (row.lights == 4 && row.casters == 30) (t == 1 ? sw1_full : sw2_full) = c.on_ms;
    }
#ifdef SYNMOV_BENCH_WITH_GL
    const Case g = run_case(*gl, 1, row.casters, row.lights, runs);
    std::printf("%-9s %-7d %-7d %8d %8.2f %8.2f %8.2f %7.2f %9d\n", "gl", gl_threads, row.lights,
                row.casters, g.off_ms, g.on_ms, g.on_ms - g.off_ms, g.build_ms,
                g.stats.volumes_drawn);
    if (row.lights == 4 && row.casters == 30) gl_full = g.on_ms;
#endif
  }
  std::printf("4 lights x 30 casters with shadows: software 1 thread %.2f ms, 2 threads %.2f ms",
              sw1_full, sw2_full);
#ifdef SYNMOV_BENCH_WITH_GL
  std::printf("; GL (%d llvmpipe threads) %.2f ms; software(2)/GL ratio %.3f", gl_threads, gl_full,
              sw2_full / gl_full);
#endif
  std::printf("\n");

  // Accuracy: stencil mask vs exact ray casts, and the two backends against each other.
  bench::print_header("shadows: agreement with ray casts (4 lights, 30 casters, every pixel)");
  Bench b = make_bench(30, 4);
  DrawList list = make_draw_list(b.scene, b.statics, b.casters, b.materials, b.camera);
  const ShadowVolumes sv = build_shadow_volumes(b.casters, list.lights, b.camera);
  list.shadows = &sv;
  RenderOptions o;
  o.channels = kChannelRgb | kChannelDepth | kChannelShadow;
  o.threads = 2;
  const FrameBuffers fb = sw->render(list, o);
  constexpr double kEdgeBand = 0.01;  // metres from a silhouette edge
  const ShadowAgreement a = compare_shadow_mask(sv, fb.depth, fb.shadow_stencil, 1, kEdgeBand);
  long long shadowed = 0, darkened = 0;
  for (std::uint16_t m : fb.shadow_stencil.pixels) shadowed += m != 0;
  for (std::uint16_t m : fb.shadow.pixels) darkened += m != 0;
  std::printf(
      "(pixel, light) pairs %lld, disagreeing %lld (%.4f%%), of which farther than %.0f mm "
      "from a silhouette edge %lld; shadowed pixels %lld (stencil), %lld (shadow channel: "
      "visibly darker)\n",
      (long long)a.sampled, (long long)a.disagree, 100.0 * a.disagree / double(a.sampled),
      kEdgeBand * 1000, (long long)a.disagree_far, shadowed, darkened);
  o.channels = kChannelRgb | kChannelDepth | kChannelShadow;
  const double with_ids = bench::time_runs([&] { sw->render(list, o); }, runs).median_ms;
  o.channels = kChannelRgb | kChannelDepth;
  const double without = bench::time_runs([&] { sw->render(list, o); }, runs).median_ms;
  std::printf("shadow channel (mask + ray-cast shadow ids) adds %.2f ms to the software frame\n",
              with_ids - without);
  // The shadow-instance pass alone: library (1 and 2 threads) against the per-pixel baseline,
  // over the shadow channel's pixels (the lost lights where darkened); the by-products as the
  // frame shows them (fb.shadow is `lost` where darkened) give back the same channel.
  ShadowShading shading;
  shading.lost = fb.shadow;
  shading.darkened = Image<std::uint8_t>(fb.shadow.width, fb.shadow.height, 1, 0);
  for (std::size_t i = 0; i < fb.shadow.pixels.size(); ++i)
    shading.darkened.pixels[i] = fb.shadow.pixels[i] != 0;
  Image<std::uint16_t> ref;
  const double ref_ms =
      bench::time_runs([&] { ref = ref_shadow_instance(sv, fb.depth, fb.shadow); }, runs).median_ms;
  RenderOptions so;
  so.channels = kChannelShadow;
  for (int t : {1, 2}) {
    so.threads = t;
    FrameBuffers ids;
    const double ms =
        bench::time_runs(
            [&] { finish_shadow_channels(list, so, fb.depth, fb.shadow, shading, ids); }, runs)
            .median_ms;
    long long diff = 0;
    for (std::size_t i = 0; i < ref.pixels.size(); ++i)
      diff += ids.shadow_instance.pixels[i] != ref.pixels[i];
    std::printf(
        "shadow ids, %d thread(s): %.2f ms, per-pixel baseline %.2f ms (ratio %.4f), pixels "
        "differing from the baseline %lld\n",
        t, ms, ref_ms, ms / ref_ms, diff);
  }
#ifdef SYNMOV_BENCH_WITH_GL
  o.channels = kChannelRgb | kChannelDepth | kChannelShadow | kChannelLabels;
  const FrameBuffers s2 = sw->render(list, o);
  const FrameBuffers g2 = gl->render(list, o);
  long long d_stencil = 0, d_mask = 0, d_id = 0, d_rgb = 0, d_lab = 0;
  for (std::size_t i = 0; i < s2.shadow.pixels.size(); ++i) {
    d_stencil += s2.shadow_stencil.pixels[i] != g2.shadow_stencil.pixels[i];
    d_mask += s2.shadow.pixels[i] != g2.shadow.pixels[i];
    d_id += s2.shadow_instance.pixels[i] != g2.shadow_instance.pixels[i];
    d_lab += s2.labels.pixels[i] != g2.labels.pixels[i];
    for (int k = 0; k < 3; ++k) d_rgb += s2.rgb.pixels[3 * i + k] != g2.rgb.pixels[3 * i + k];
  }
  std::printf(
      "software vs GL: stencil mask %lld px, shadow channel %lld px, shadow ids %lld px, "
      "labels %lld px, RGB %lld values differ\n",
      d_stencil, d_mask, d_id, d_lab, d_rgb);
#endif
  return 0;
}
