// Same frames through the software rasterizer and the GL backend (llvmpipe), in one run:
// ms per frame for each, the ratio software / GL, and how far the outputs differ (differing
// pixels per channel), at 640x480 and 1280x720, all channels, 1 and 2 threads.
//
// llvmpipe fixes its thread count per process (LP_NUM_THREADS, read once), so the parent
// re-runs this program once per thread count with LP_NUM_THREADS set; each child times both
// backends with that many threads, so each ratio compares runs of the same process.
//
//   gl_backend_bench            all thread counts (children)
//   SYNMOV_BENCH_RUNS=N         timed runs per measurement (default 5)
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "bench_harness.h"
#include "synmov/gl_backend.h"
#include "synmov/lib.h"
#include "synmov/raster.h"

namespace {

constexpr synmov::ChannelMask kAll =
    synmov::kChannelRgb | synmov::kChannelDepth | synmov::kChannelInstance | synmov::kChannelObject;

struct Frame {
  std::string name;
  synmov::Scene scene;
  synmov::StaticGeometry statics;
  synmov::Camera camera;  // at the scene's own resolution; resized per benchmark size
};

void add_grid(synmov::Mesh& m, glm::dvec3 o, glm::dvec3 u, glm::dvec3 v, int nu, int nv) {
  const glm::vec3 n = glm::vec3(glm::normalize(glm::cross(u, v)));
  const std::uint32_t base = std::uint32_t(m.positions.size());
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      m.positions.push_back(glm::vec3(o + (double(i) / nu) * u + (double(j) / nv) * v));
      m.normals.push_back(n);
      m.uvs.push_back(glm::vec2(float(i) / nu, float(j) / nv));
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const std::uint32_t a = base + j * (nu + 1) + i, b = a + 1, c = a + nu + 2, d = a + nu + 1;
      m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
    }
}

// ~50k static triangles (a 100x100 floor grid and four 75x50 wall grids, 50,000 triangles)
// plus 30 boxes of 960 triangles (each face an 8x10 grid), three lights.
Frame synthetic() {
  Frame f;
  f.name = "synthetic_50k_plus_30_boxes";
  f.scene.ambient = glm::vec3(0.06f);
  f.statics.materials = {{glm::vec3(0.6f, 0.6f, 0.55f), -1}, {glm::vec3(0.7f, 0.5f, 0.4f), -1}};
  synmov::Mesh floor;
  floor.name = "floor";
  floor.object_id = 1;
  add_grid(floor, {-10, -10, 0}, {20, 0, 0}, {0, 20, 0}, 100, 100);
  f.statics.meshes.push_back(floor);
  const glm::dvec3 corners[4] = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
  for (int w = 0; w < 4; ++w) {
    synmov::Mesh wall;
    wall.name = "wall" + std::to_string(w);
    wall.object_id = std::uint16_t(2 + w);
    // Inward facing: from corner w+1 back to corner w, up.
    add_grid(wall, corners[(w + 1) % 4], corners[w] - corners[(w + 1) % 4], {0, 0, 4}, 75, 50);
    f.statics.meshes.push_back(wall);
  }
  synmov::RandomStream rs(7, 1, 0);
  for (int b = 0; b < 30; ++b) {
    synmov::Mesh box;
    box.name = "box" + std::to_string(b);
    box.material = 1;
    box.object_id = std::uint16_t(10 + b);
    box.instance_id = std::uint16_t(1 + b);
    const glm::dvec3 c{rs.uniform(-8, 8), rs.uniform(-8, 8), 0.0};
    const double s = rs.uniform(0.3, 0.8), h = rs.uniform(0.5, 2.0);
    const glm::dvec3 x{s, 0, 0}, y{0, s, 0}, z{0, 0, h};
    const glm::dvec3 lo = c - 0.5 * x - 0.5 * y;
    add_grid(box, lo, y, x, 8, 10);           // bottom (-z)
    add_grid(box, lo + z, x, y, 8, 10);       // top
    add_grid(box, lo, x, z, 8, 10);           // -y
    add_grid(box, lo + x + y, -x, z, 8, 10);  // +y
    add_grid(box, lo + y, -y, z, 8, 10);      // -x
    add_grid(box, lo + x, y, z, 8, 10);       // +x
    f.statics.meshes.push_back(box);
  }
  for (int l = 0; l < 3; ++l) {
    synmov::PointLight light;
    light.id = "l" + std::to_string(l);
    light.position = {-6.0 + 6.0 * l, 2.0 * l - 2.0, 3.5};
    light.intensity = glm::vec3(6.0f);
    light.linear = 0.05f;
    light.quadratic = 0.1f;
    f.scene.lights.push_back(light);
  }
  f.camera.near = 0.05;
  f.camera.width = 640;
  f.camera.height = 480;
  f.camera.fx = f.camera.fy = 500;
  f.camera.cx = 319.5;
  f.camera.cy = 239.5;
  f.camera.look_at({-9, -9, 2.5}, {3, 3, 0.8});
  return f;
}

std::vector<Frame> frames() {
  std::vector<Frame> v;
  v.push_back(synthetic());
  const synmov::Scene museum = synmov::builtin_museum();
  for (const synmov::Camera& cam : museum.cameras) {
    Frame f;
    f.name = "museum_" + cam.id;
    f.scene = museum;
    f.statics = synmov::build_static_geometry(museum);
    f.camera = cam;
    v.push_back(std::move(f));
  }
  return v;
}

template <class T>
long long differing(const synmov::Image<T>& a, const synmov::Image<T>& b) {
  long long n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      bool d = false;
      for (int c = 0; c < a.channels; ++c) d = d || a.at(x, y, c) != b.at(x, y, c);
      n += d;
    }
  return n;
}

int run_child(int threads) {
  auto sw = synmov::make_software_renderer();
  auto gl = synmov::make_gl_renderer(threads);
  const int runs = synmov::bench::runs_from_env(5);
  std::printf("threads %d: software RenderOptions::threads = %d, GL %s\n", threads, threads,
              synmov::gl_renderer_description(*gl).c_str());
  std::printf("%-34s %-9s %7s %9s %9s %7s | %s\n", "frame", "size", "tris", "sw ms", "gl ms",
              "sw/gl", "differing pixels sw vs gl: inst obj wdepth rgb (max |d|)");
  for (const Frame& f : frames()) {
    for (const auto& [w, h] : {std::pair{640, 480}, std::pair{1280, 720}}) {
      const synmov::Camera cam = f.camera.resized(w, h);
      const synmov::DrawList list = synmov::make_draw_list(f.scene, f.statics, {}, {}, cam);
      const synmov::RenderOptions opt{kAll, threads};
      synmov::FrameBuffers a, b;
      const auto ts = synmov::bench::time_runs([&] { a = sw->render(list, opt); }, runs);
      const auto tg = synmov::bench::time_runs([&] { b = gl->render(list, opt); }, runs);
      int max_rgb = 0;
      for (std::size_t i = 0; i < a.rgb.pixels.size(); ++i)
        max_rgb = std::max(max_rgb, std::abs(int(a.rgb.pixels[i]) - int(b.rgb.pixels[i])));
      std::printf("%-34s %4dx%-4d %7zu %9.2f %9.2f %7.2f | %lld %lld %lld %lld (%d)\n",
                  f.name.c_str(), w, h, list.indices.size() / 3, ts.median_ms, tg.median_ms,
                  ts.median_ms / tg.median_ms, differing(a.instance, b.instance),
                  differing(a.object, b.object), differing(a.window_depth, b.window_depth),
                  differing(a.rgb, b.rgb), max_rgb);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 3 && std::string(argv[1]) == "--child") return run_child(std::atoi(argv[2]));
    synmov::bench::print_header("gl_backend: software rasterizer vs GL (llvmpipe), median ms");
    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    int rc = 0;
    for (int t : {1, 2}) {
      std::fflush(stdout);
      const std::string cmd =
          "LP_NUM_THREADS=" + std::to_string(t) + " '" + self + "' --child " + std::to_string(t);
      rc |= std::system(cmd.c_str());
    }
    return rc == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gl_backend_bench: %s\n", e.what());
    return 1;
  }
}
