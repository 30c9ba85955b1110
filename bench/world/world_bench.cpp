// Culling in the built-in museum with people: WorldOptions::cull on and off (texel 0.25 m, bake
// without cache), frames 800 and 2300, the 4 cameras at 640x480, every channel (kAllChannels),
// software renderer, 1 render thread. Per camera and frame: the whole World::render (draw
// list, shadow volumes, render), median of SYNMOV_BENCH_RUNS (5) runs after one warm-up, the
// two worlds timed alternately so that load drift hits both alike; the triangles of the draw
// list and of the shadow volumes; and a check that every output buffer of the culled frame
// equals the unculled one byte for byte (exit 1 if not): rgb, depth, window_depth, instance,
// object, shadow, shadow_instance, labels. FrameBuffers::shadow_stencil, the raw stencil mask
// kept for checks of the volumes against ray casts, is no output (synmov render never writes
// it) and differs by design where a skipped volume would only have covered pixels its light
// does not reach: the "stencil px" column counts those pixels.
//
// Both worlds render the same FrameContent (the culled world's people_at): posing and lighting
// the people does not depend on `cull`, so this times and checks the culling of the frame only.
//
// Usage: world_bench [--threads T]   (T: crowd and bake workers, default 2)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "bench_harness.h"
#include "synmov/lib.h"
#include "synmov/raster.h"
#include "synmov/world.h"

using namespace synmov;

namespace {

constexpr int kFrameWidth = 640, kFrameHeight = 480;

template <class T>
bool same(const Image<T>& a, const Image<T>& b) {
  return a.width == b.width && a.height == b.height && a.channels == b.channels &&
         (a.pixels.empty() ||
          std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(T)) == 0);
}

// The names of the buffers that differ ("" when none).
std::string differing(const FrameBuffers& a, const FrameBuffers& b) {
  std::string out;
  auto check = [&](bool eq, const char* name) {
    if (!eq) out += std::string(out.empty() ? "" : ",") + name;
  };
  check(same(a.rgb, b.rgb), "rgb");
  check(same(a.depth, b.depth), "depth");
  check(same(a.window_depth, b.window_depth), "window_depth");
  check(same(a.instance, b.instance), "instance");
  check(same(a.object, b.object), "object");
  check(same(a.shadow, b.shadow), "shadow");
  check(same(a.shadow_instance, b.shadow_instance), "shadow_instance");
  check(same(a.labels, b.labels), "labels");
  return out;
}

long differing_pixels(const Image<std::uint16_t>& a, const Image<std::uint16_t>& b) {
  if (a.pixels.size() != b.pixels.size()) return -1;
  long n = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) n += a.pixels[i] != b.pixels[i];
  return n;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc)
      threads = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: world_bench [--threads T]\n");
      return 2;
    }
  }
  const int runs = bench::runs_from_env(5);
  const Scene scene = builtin_museum();
  std::vector<Camera> cams;
  for (const Camera& c : scene.cameras) cams.push_back(c.resized(kFrameWidth, kFrameHeight));

  WorldOptions wo;
  wo.people = true;
  wo.threads = threads;
  wo.texel_size = 0.25;
  wo.bake_cache = "";
  wo.cull = true;
  World culled(scene, wo);
  wo.cull = false;
  World unculled(scene, wo);

  bench::print_header("culling in the built-in museum with people");
  std::printf(
      "%zu cameras at %dx%d, all channels, software renderer, 1 render thread, texel %.2f m; "
      "World::render (draw list + shadow volumes + render), median of %d runs (1 warm-up)\n",
      cams.size(), kFrameWidth, kFrameHeight, wo.texel_size, runs);
  std::printf("%6s %-16s | %9s %9s %6s | %8s %8s %6s | %9s %9s %6s | %10s | %s\n", "frame",
              "camera", "cull ms", "all ms", "ratio", "tris", "all tris", "share", "sv tris",
              "all sv", "share", "stencil px", "same");
  const std::unique_ptr<Renderer> sw = make_software_renderer();
  RenderOptions opt;
  opt.channels = kAllChannels;
  opt.threads = 1;
  bool all_same = true;
  double sum_c = 0, sum_u = 0, sum_pc = 0, sum_pu = 0;
  long long tri_c = 0, tri_u = 0, sv_c = 0, sv_u = 0;
  for (int frame : {800, 2300}) {
    const auto s0 = std::chrono::steady_clock::now();
    const FrameContent content = culled.people_at(frame);
    const double sim_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
    std::printf("frame %d: %zu person meshes (simulated and lit in %.1f s)\n", frame,
                content.dynamic.size(), sim_s);
    for (const Camera& cam : cams) {
      std::vector<double> mc, mu, pc, pu;
      // The CPU part alone: draw list and shadow volumes.
      auto prep = [&](const World& w) {
        const auto a = std::chrono::steady_clock::now();
        const DrawList l = w.draw_list(content, cam);
        const ShadowVolumes v = w.shadow_volumes(content, l, cam);
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a)
            .count();
      };
      for (int run = -1; run < runs; ++run) {
        const double p_c = prep(culled), p_u = prep(unculled);
        if (run >= 0) pc.push_back(p_c), pu.push_back(p_u);
        auto a = std::chrono::steady_clock::now();
        const FrameBuffers fc = culled.render(*sw, content, cam, opt);
        auto b = std::chrono::steady_clock::now();
        const FrameBuffers fu = unculled.render(*sw, content, cam, opt);
        auto c = std::chrono::steady_clock::now();
        if (run >= 0) {
          mc.push_back(std::chrono::duration<double, std::milli>(b - a).count());
          mu.push_back(std::chrono::duration<double, std::milli>(c - b).count());
        }
      }
      const FrameBuffers fc = culled.render(*sw, content, cam, opt);
      const FrameBuffers fu = unculled.render(*sw, content, cam, opt);
      const std::string diff = differing(fc, fu);
      all_same = all_same && diff.empty();
      const DrawList lc = culled.draw_list(content, cam), lu = unculled.draw_list(content, cam);
      const ShadowVolumes vc = culled.shadow_volumes(content, lc, cam),
                          vu = unculled.shadow_volumes(content, lu, cam);
      const long long tc = (long long)(lc.indices.size() / 3),
                      tu = (long long)(lu.indices.size() / 3);
      const long long svc = vc.stats.volume_triangles, svu = vu.stats.volume_triangles;
      const double c_ms = median(mc), u_ms = median(mu);
      sum_pc += median(pc), sum_pu += median(pu);
      sum_c += c_ms, sum_u += u_ms, tri_c += tc, tri_u += tu, sv_c += svc, sv_u += svu;
      std::printf(
          "%6d %-16s | %9.2f %9.2f %6.2f | %8lld %8lld %5.0f%% | %9lld %9lld %5.0f%% | %10ld | "
          "%s\n",
          frame, cam.id.c_str(), c_ms, u_ms, c_ms / u_ms, tc, tu, 100.0 * tc / tu, svc, svu,
          svu ? 100.0 * svc / svu : 0.0, differing_pixels(fc.shadow_stencil, fu.shadow_stencil),
          diff.empty() ? "yes" : diff.c_str());
      std::fflush(stdout);
    }
  }
  std::printf(
      "%6s %-16s | %9.2f %9.2f %6.2f | %8lld %8lld %5.0f%% | %9lld %9lld %5.0f%% | %10s |\n", "all",
      "(sum)", sum_c, sum_u, sum_c / sum_u, tri_c, tri_u, 100.0 * tri_c / tri_u, sv_c, sv_u,
      sv_u ? 100.0 * sv_c / sv_u : 0.0, "");
  std::printf(
      "of which draw list + shadow volumes (CPU, no render): culled %.2f ms, unculled "
      "%.2f ms (sum over the rows above)\n",
      sum_pc, sum_pu);
  if (!all_same) {
    std::printf("culled and unculled frames DIFFER (see the 'same' column)\n");
    return 1;
  }
  std::printf(
      "culled and unculled frames identical on every output channel, every camera and frame\n");
  return 0;
}
