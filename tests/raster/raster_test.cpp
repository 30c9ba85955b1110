// Pins the software rasterizer's rules: watertight fill rule (shared edges, meshes, fans, pixel
// centres on edges), degenerate and huge triangles, clipping at the near plane, input errors,
// depth order and 24-bit depth values, requested channels only, thread-count independence.
#include <doctest/doctest.h>

#include "test_meshes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "raster_test_util.h"
#include "synmov/lib.h"
#include "synmov/raster.h"

using namespace raster_test;
using synmov::Image;

namespace {

int count_equal(const Image<std::uint16_t>& img, int value) {
  return int(std::count(img.pixels.begin(), img.pixels.end(), std::uint16_t(value)));
}

// Output row (0 = top) of GL window row py.
int out_row(const DrawList& list, int py) {
  return list.height - 1 - py;
}

// Signed area test in double for "pixel centre strictly inside a convex polygon by margin".
bool inside_convex(const std::vector<glm::dvec2>& poly, glm::dvec2 p, double margin) {
  double sign = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const glm::dvec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    const glm::dvec2 e = b - a;
    const double cross = (e.x * (p.y - a.y) - e.y * (p.x - a.x)) / glm::length(e);
    if (sign == 0) sign = cross > 0 ? 1 : -1;
    if (cross * sign < margin) return false;
  }
  return true;
}

// A 64x64 window-space floor (two triangles covering the frame, world = window position in
// pixels, z = 0.5, normal +z, front facing) with albedo 1 and ambient 0.
DrawList lit_floor(int chart = -1) {
  DrawList list = empty_list(64, 64);
  list.ambient = glm::vec3(0.0f);
  list.materials[0].albedo = glm::vec3(1.0f);
  std::vector<DrawVertex> v = {window_vertex(list, 0, 0),   window_vertex(list, 64, 0),
                               window_vertex(list, 64, 64), window_vertex(list, 0, 0),
                               window_vertex(list, 64, 64), window_vertex(list, 0, 64)};
  // Lightmap s runs from texel centre 0 (x = 0) to texel centre 1 (x = 64) of a 2x1 chart.
  for (DrawVertex& d : v) d.lightmap = glm::vec2(0.5f + d.world.x / 64.0f, 0.5f);
  add_batch(list, v, 1);
  list.batches[0].chart = chart;
  return list;
}

synmov::FrameBuffers render_rgb(const DrawList& list, bool simd = true, int threads = 1) {
  synmov::SoftwareRasterConfig cfg;
  cfg.use_simd = simd;
  return synmov::make_software_renderer(cfg)->render(list, {synmov::kChannelRgb, threads});
}

// Sum of the channels' linear values over pixel i: the interval [lo, hi] the clamped linear
// colour sum lies in, given its sRGB bytes (byte k encodes [threshold k, threshold k+1)).
void linear_sum_bounds(const Image<std::uint8_t>& rgb, std::size_t i, double& lo, double& hi) {
  const std::array<float, 256>& t = synmov::srgb8_thresholds();
  lo = hi = 0.0;
  for (int c = 0; c < 3; ++c) {
    const int k = rgb.pixels[3 * i + c];
    lo += k == 0 ? 0.0 : double(t[k]);
    hi += k == 255 ? 1.0 : double(t[k + 1]);
  }
}

// A closed box (4 vertices per face), counter-clockwise seen from outside.
synmov::Mesh box(glm::dvec3 lo, glm::dvec3 hi, std::uint16_t instance) {
  return synmov::test::box_mesh("box", lo, hi, instance);
}

}  // namespace

TEST_SUITE("raster") {
  TEST_CASE("renderer is named software") {
    CHECK(synmov::make_software_renderer()->name() == "software");
  }

  TEST_CASE("two triangles sharing an edge cover every pixel of their quad exactly once") {
    synmov::RandomStream rng(7, 0, 0);
    for (int trial = 0; trial < 200; ++trial) {
      DrawList list = empty_list(64, 64);
      // A random convex quad: four points on a circle at increasing angles (< 2 pi in all).
      std::vector<glm::dvec2> quad;
      const glm::dvec2 c{rng.uniform(20, 44), rng.uniform(20, 44)};
      const double radius = rng.uniform(5, 18);
      double angle = rng.uniform(0, 6.283);
      for (int k = 0; k < 4; ++k) {
        angle += rng.uniform(0.5, 1.5);
        quad.push_back(c + glm::dvec2(std::cos(angle), std::sin(angle)) * radius);
      }
      // Snap some corners onto pixel centres and edges to hit the ties.
      if (trial % 3 == 0)
        for (glm::dvec2& q : quad) q = glm::floor(q) + 0.5;
      add_window_tri(list, quad[0], quad[1], quad[2], 1);
      add_window_tri(list, quad[0], quad[2], quad[3], 2);
      const Image<std::uint16_t> cov = synmov::rasterize_coverage(list);
      CHECK(count_equal(cov, 2) == 0);
      int missing = 0;
      for (int py = 0; py < 64; ++py)
        for (int px = 0; px < 64; ++px)
          if (inside_convex(quad, {px + 0.5, py + 0.5}, 0.01) && cov.at(px, out_row(list, py)) != 1)
            ++missing;
      CHECK(missing == 0);
    }
  }

  TEST_CASE("a jittered mesh of 10082 triangles tiling the view covers each pixel exactly once") {
    DrawList list = empty_list(256, 256);
    constexpr int kN = 72;  // 72 x 72 points -> 71 * 71 * 2 triangles
    synmov::RandomStream rng(11, 0, 0);
    std::vector<glm::dvec2> pts(kN * kN);
    for (int j = 0; j < kN; ++j)
      for (int i = 0; i < kN; ++i) {
        // Border points lie outside the view (so triangles there are clipped); inner points are
        // jittered by up to a quarter of the 3.77-pixel spacing (quads stay convex), a third of
        // them onto pixel centres.
        double x = -6.0 + i * (268.0 / (kN - 1)), y = -6.0 + j * (268.0 / (kN - 1));
        if (i > 0 && i < kN - 1 && j > 0 && j < kN - 1) {
          x += rng.uniform(-0.45, 0.45);
          y += rng.uniform(-0.45, 0.45);
          if (rng.uniform() < 0.33) {
            x = std::floor(x) + 0.5;
            y = std::floor(y) + 0.5;
          }
        }
        pts[j * kN + i] = {x, y};
      }
    int n_tris = 0;
    for (int j = 0; j + 1 < kN; ++j)
      for (int i = 0; i + 1 < kN; ++i) {
        const glm::dvec2 a = pts[j * kN + i], b = pts[j * kN + i + 1];
        const glm::dvec2 c = pts[(j + 1) * kN + i + 1], d = pts[(j + 1) * kN + i];
        const bool flip_diag = rng.uniform() < 0.5, flip_wind = rng.uniform() < 0.5;
        if (!flip_diag) {
          if (flip_wind) {
            add_window_tri(list, a, c, b, 1);
            add_window_tri(list, a, d, c, 1);
          } else {
            add_window_tri(list, a, b, c, 1);
            add_window_tri(list, a, c, d, 1);
          }
        } else {
          add_window_tri(list, a, b, d, 1);
          add_window_tri(list, flip_wind ? c : b, flip_wind ? b : c, d, 1);
        }
        n_tris += 2;
      }
    CHECK(n_tris == 10082);
    const Image<std::uint16_t> cov = synmov::rasterize_coverage(list, 2);
    CHECK(count_equal(cov, 1) == 256 * 256);
  }

  TEST_CASE("a fan around a shared vertex covers each pixel once, on and off pixel centres") {
    for (const glm::dvec2 centre :
         {glm::dvec2(32.5, 32.5), glm::dvec2(31.0, 30.0), glm::dvec2(32.3, 33.71)}) {
      DrawList list = empty_list(64, 64);
      constexpr int kSpokes = 13;
      std::vector<glm::dvec2> rim;
      for (int k = 0; k < kSpokes; ++k) {
        const double a = 6.283185307179586 * k / kSpokes;
        rim.push_back(centre + 20.0 * glm::dvec2(std::cos(a), std::sin(a)));
      }
      for (int k = 0; k < kSpokes; ++k)
        add_window_tri(list, centre, rim[k], rim[(k + 1) % kSpokes], 1);
      const Image<std::uint16_t> cov = synmov::rasterize_coverage(list);
      CHECK(count_equal(cov, 2) == 0);
      int bad = 0;
      for (int py = 0; py < 64; ++py)
        for (int px = 0; px < 64; ++px)
          if (inside_convex(rim, {px + 0.5, py + 0.5}, 0.01) && cov.at(px, out_row(list, py)) != 1)
            ++bad;
      CHECK(bad == 0);
    }
  }

  TEST_CASE("pixel centres on left and bottom edges are in, on right and top edges out") {
    // Rectangle with corners on pixel centres: x in [2.5, 6.5], y in [3.5, 9.5] (GL, y up).
    // Left column 2 and bottom row 3 are in; right column 6 and top row 9 are out.
    for (int winding = 0; winding < 2; ++winding) {
      DrawList list = empty_list(16, 16);
      const glm::dvec2 a{2.5, 3.5}, b{6.5, 3.5}, c{6.5, 9.5}, d{2.5, 9.5};
      if (winding == 0) {
        add_window_tri(list, a, b, c, 1);
        add_window_tri(list, a, c, d, 1);
      } else {
        add_window_tri(list, a, c, b, 1);
        add_window_tri(list, a, d, c, 1);
      }
      const Image<std::uint16_t> cov = synmov::rasterize_coverage(list);
      for (int py = 0; py < 16; ++py)
        for (int px = 0; px < 16; ++px) {
          const bool in = px >= 2 && px <= 5 && py >= 3 && py <= 8;
          CHECK(cov.at(px, out_row(list, py)) == (in ? 1 : 0));
        }
    }
    // Single triangles: a horizontal bottom edge through centres is in, a horizontal top edge is
    // out; a vertical left edge is in, a vertical right edge is out.
    struct Case {
      glm::dvec2 a, b, c;
      int px, py;
      bool in;
    };
    const Case cases[] = {
        {{1.5, 4.5}, {12.5, 4.5}, {6.5, 12.0}, 6, 4, true},  // bottom edge y = 4.5
        {{1.5, 4.5}, {12.5, 4.5}, {6.5, 0.2}, 6, 4, false},  // top edge y = 4.5
        {{4.5, 1.5}, {4.5, 12.5}, {12.0, 6.5}, 4, 6, true},  // left edge x = 4.5
        {{4.5, 1.5}, {4.5, 12.5}, {0.2, 6.5}, 4, 6, false},  // right edge x = 4.5
        // A diagonal through centres is a left edge of the triangle to its lower right (in)
        // and a right edge of the one to its upper left (out).
        {{1.5, 1.5}, {13.5, 13.5}, {13.5, 1.5}, 7, 7, true},
        {{1.5, 1.5}, {13.5, 13.5}, {1.5, 13.5}, 7, 7, false},
    };
    for (const Case& k : cases)
      for (int winding = 0; winding < 2; ++winding) {
        DrawList list = empty_list(16, 16);
        if (winding == 0)
          add_window_tri(list, k.a, k.b, k.c, 1);
        else
          add_window_tri(list, k.a, k.c, k.b, 1);
        const Image<std::uint16_t> cov = synmov::rasterize_coverage(list);
        CHECK(cov.at(k.px, out_row(list, k.py)) == (k.in ? 1 : 0));
      }
  }

  TEST_CASE("degenerate triangles draw nothing") {
    DrawList list = empty_list(32, 32);
    add_window_tri(list, {3, 3}, {20, 20}, {10, 10}, 1);                  // collinear
    add_window_tri(list, {5.5, 5.5}, {5.5, 5.5}, {5.5, 5.5}, 2);          // one point
    add_window_tri(list, {4.5, 8.5}, {25.5, 8.5}, {12.5, 8.5}, 3);        // zero height on centres
    add_window_tri(list, {7.5, 2.5}, {7.5, 2.5}, {20.5, 30.5}, 4);        // repeated vertex
    add_window_tri(list, {10, 10}, {10.001, 10.001}, {10.002, 10.0}, 5);  // area 0 after snapping
    const Image<std::uint16_t> cov = synmov::rasterize_coverage(list);
    CHECK(count_equal(cov, 0) == 32 * 32);
    const synmov::FrameBuffers fb = synmov::make_software_renderer()->render(list, {kAll, 1});
    for (auto v : fb.object.pixels) CHECK(v == 0);
  }

  TEST_CASE("huge triangles are clipped and still cover the view exactly once") {
    DrawList list = empty_list(128, 128);
    const double far = 1.0e6;  // pixels
    // Shared edge from (-far, -far + 64) to (far, far + 64): through the view's diagonal.
    const glm::dvec2 a{-far, -far + 64}, b{far, far + 64};
    add_window_tri(list, a, {far, -far}, b, 1);
    add_window_tri(list, a, b, {-far, far}, 2);
    const Image<std::uint16_t> cov = synmov::rasterize_coverage(list);
    CHECK(count_equal(cov, 1) == 128 * 128);
    // The shared edge passes through the view: both ids appear, each pixel has one.
    const synmov::FrameBuffers fb =
        synmov::make_software_renderer()->render(list, {synmov::kChannelObject, 1});
    CHECK(count_equal(fb.object, 1) > 0);
    CHECK(count_equal(fb.object, 2) > 0);
    CHECK(count_equal(fb.object, 1) + count_equal(fb.object, 2) == 128 * 128);
  }

  TEST_CASE("triangles crossing the near plane are clipped; wholly behind ones vanish") {
    const synmov::Camera cam = test_camera(64, 48);
    DrawList list = empty_list(64, 48);
    list.near = float(cam.near);
    // A floor quad from behind the camera (y = -3) to far ahead, under the camera (z = -1).
    const glm::dvec3 q[4] = {{-50, -3, -1}, {50, -3, -1}, {50, 60, -1}, {-50, 60, -1}};
    auto vert = [&](const glm::dvec3& p) {
      DrawVertex v;
      v.clip = glm::vec4(cam.to_clip(p));
      v.world = glm::vec3(p);
      v.normal = glm::vec3(0, 0, 1);
      v.uv = glm::vec2(0);
      return v;
    };
    add_batch(list, {vert(q[0]), vert(q[1]), vert(q[2]), vert(q[0]), vert(q[2]), vert(q[3])}, 1);
    // Wholly behind the camera.
    add_batch(list, {vert({-1, -2, 0}), vert({1, -2, 0}), vert({0, -2, 1})}, 2);
    const synmov::FrameBuffers fb = synmov::make_software_renderer()->render(list, {kAll, 1});
    CHECK(count_equal(fb.object, 2) == 0);
    // The floor fills the lower half of the image (below the horizon at row cy = 23.5) and
    // nothing above it.
    int floor_pixels = 0, above = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 64; ++x) {
        if (fb.object.at(x, y) == 1) {
          ++floor_pixels;
          if (y < 24) ++above;
        }
      }
    CHECK(above == 0);
    CHECK(floor_pixels >= 64 * 23);
    // Metric depth along the optical axis is -z_world / direction... check one pixel exactly:
    // bottom row centre looks down at angle atan((47 - 23.5) / fy); depth = 1 / tan(angle).
    const double expected = cam.fy / (47 - cam.cy) * 1.0;
    CHECK(fb.depth.at(32, 47) == doctest::Approx(expected).epsilon(1e-4));
    const Image<std::uint16_t> cov = synmov::rasterize_coverage(list);
    CHECK(count_equal(cov, 2) == 0);
  }

  TEST_CASE("non-finite clip coordinates are rejected with an Error") {
    for (float bad :
         {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
          -std::numeric_limits<float>::infinity()}) {
      for (int comp = 0; comp < 4; ++comp) {
        DrawList list = empty_list(16, 16);
        add_window_tri(list, {1, 1}, {10, 1}, {5, 10}, 1);
        list.vertices[1].clip[comp] = bad;
        CHECK_THROWS_AS(synmov::make_software_renderer()->render(list, {kAll, 1}), synmov::Error);
        CHECK_THROWS_AS(synmov::rasterize_coverage(list), synmov::Error);
      }
    }
  }

  TEST_CASE("invalid draw lists and options are rejected with an Error") {
    auto renderer = synmov::make_software_renderer();
    DrawList list = empty_list(16, 16);
    add_window_tri(list, {1, 1}, {10, 1}, {5, 10}, 1);
    CHECK_NOTHROW(renderer->render(list, {kAll, 1}));
    CHECK_THROWS_AS(renderer->render(list, {kAll, 0}), synmov::Error);
    DrawList l2 = list;
    l2.indices[2] = 99;
    CHECK_THROWS_AS(renderer->render(l2, {kAll, 1}), synmov::Error);
    l2 = list;
    l2.batches[0].index_count = 2;
    CHECK_THROWS_AS(renderer->render(l2, {kAll, 1}), synmov::Error);
    l2 = list;
    l2.batches[0].material = 3;
    CHECK_THROWS_AS(renderer->render(l2, {kAll, 1}), synmov::Error);
    l2 = list;
    l2.materials[0].texture = 0;  // no textures in the list
    CHECK_THROWS_AS(renderer->render(l2, {kAll, 1}), synmov::Error);
    l2 = list;
    l2.width = 0;
    CHECK_THROWS_AS(renderer->render(l2, {kAll, 1}), synmov::Error);
  }

  TEST_CASE("depth test is less-than: the first of equal depths wins, a nearer later one wins") {
    DrawList list = empty_list(32, 32);
    add_window_tri(list, {2, 2}, {30, 2}, {2, 30}, 1, 0.5);
    add_window_tri(list, {2, 2}, {30, 2}, {2, 30}, 2, 0.5);   // same depth: loses
    add_window_tri(list, {2, 2}, {14, 2}, {2, 14}, 3, 0.25);  // nearer: wins
    add_window_tri(list, {2, 2}, {20, 2}, {2, 20}, 4, 0.75);  // farther: loses
    const synmov::FrameBuffers fb =
        synmov::make_software_renderer()->render(list, {synmov::kChannelObject, 1});
    CHECK(count_equal(fb.object, 2) == 0);
    CHECK(count_equal(fb.object, 4) == 0);
    CHECK(count_equal(fb.object, 3) > 0);
    CHECK(count_equal(fb.object, 1) > count_equal(fb.object, 3));
  }

  TEST_CASE("24-bit depth on a known plane is round(z * 0xffffff) of the analytic value") {
    DrawList list = empty_list(128, 128);
    // Window depth z = 0.1 + 0.004 x + 0.0025 y (w = 1, so window z = clip z).
    auto zf = [](double x, double y) { return 0.1 + 0.004 * x + 0.0025 * y; };
    std::vector<DrawVertex> v;
    for (glm::dvec2 p : {glm::dvec2(-3, -5), glm::dvec2(140, 2), glm::dvec2(10, 131)})
      v.push_back(window_vertex(list, p.x, p.y, zf(p.x, p.y)));
    add_batch(list, v, 1);
    const synmov::FrameBuffers fb =
        synmov::make_software_renderer()->render(list, {synmov::kChannelDepth, 1});
    int checked = 0, worst = 0;
    for (int py = 0; py < 128; ++py)
      for (int px = 0; px < 128; ++px) {
        const std::uint32_t got = fb.window_depth.at(px, out_row(list, py));
        if (got == 0xffffffu) continue;
        const double z = std::clamp(zf(px + 0.5, py + 0.5), 0.0, 1.0);
        const long expected = std::lround(z * 16777215.0);
        worst = std::max(worst, int(std::abs(long(got) - expected)));
        ++checked;
      }
    CHECK(checked > 80 * 80);
    CHECK(worst <= 1);
  }

  TEST_CASE("channels that are not requested are empty") {
    DrawList list = empty_list(16, 16);
    add_window_tri(list, {1, 1}, {15, 1}, {5, 15}, 1);
    auto r = synmov::make_software_renderer();
    synmov::FrameBuffers fb = r->render(list, {0, 1});
    CHECK(fb.rgb.empty());
    CHECK(fb.depth.empty());
    CHECK(fb.window_depth.empty());
    CHECK(fb.instance.empty());
    CHECK(fb.object.empty());
    fb = r->render(list, {synmov::kChannelInstance, 1});
    CHECK(fb.rgb.empty());
    CHECK(fb.depth.empty());
    CHECK(fb.window_depth.empty());
    CHECK(fb.object.empty());
    CHECK(fb.instance.width == 16);
    fb = r->render(list, {synmov::kChannelDepth, 1});
    CHECK(fb.rgb.empty());
    CHECK(fb.instance.empty());
    CHECK(fb.depth.width == 16);
    CHECK(fb.window_depth.width == 16);
    fb = r->render(list, {synmov::kChannelRgb, 1});
    CHECK(fb.depth.empty());
    CHECK(fb.object.empty());
    CHECK(fb.rgb.channels == 3);
  }

  TEST_CASE("empty pixels keep the clear values") {
    DrawList list = empty_list(8, 8);
    const synmov::FrameBuffers fb = synmov::make_software_renderer()->render(list, {kAll, 1});
    for (auto v : fb.rgb.pixels) CHECK(v == 0);
    for (float d : fb.depth.pixels) CHECK(d == std::numeric_limits<float>::infinity());
    for (auto d : fb.window_depth.pixels) CHECK(d == 0xffffffu);
    for (auto v : fb.instance.pixels) CHECK(v == 0);
  }

  TEST_CASE("every channel is identical for 1, 2 and 8 threads") {
    const synmov::Camera cam = test_camera(300, 200);  // partial tiles on both axes
    const DrawList list = random_scene(cam, 4000, 99);
    auto r = synmov::make_software_renderer();
    const synmov::FrameBuffers f1 = r->render(list, {kAll, 1});
    int covered = 0;
    for (auto v : f1.object.pixels) covered += v != 0;
    CHECK(covered > 300 * 200 / 2);  // the scene is not trivially empty
    for (int threads : {2, 8}) {
      const synmov::FrameBuffers fn = r->render(list, {kAll, threads});
      CHECK(synmov::sha256_hex(fn.rgb) == synmov::sha256_hex(f1.rgb));
      CHECK(synmov::sha256_hex(fn.depth) == synmov::sha256_hex(f1.depth));
      CHECK(synmov::sha256_hex(fn.window_depth) == synmov::sha256_hex(f1.window_depth));
      CHECK(synmov::sha256_hex(fn.instance) == synmov::sha256_hex(f1.instance));
      CHECK(synmov::sha256_hex(fn.object) == synmov::sha256_hex(f1.object));
      CHECK(synmov::sha256_hex(synmov::rasterize_coverage(list, threads)) ==
            synmov::sha256_hex(synmov::rasterize_coverage(list, 1)));
    }
  }

  TEST_CASE("a closed mesh around the camera crossing the near plane stays watertight") {
    // A cube of side 2 centred on the camera: every face crosses or surrounds the view, and the
    // near plane cuts the faces beside the camera. Every pixel sees exactly one front layer
    // of... no: coverage counts all layers. Looking from inside, each view ray leaves the cube
    // exactly once, so every pixel has coverage 1.
    const synmov::Camera cam = test_camera(96, 64);
    DrawList list = empty_list(96, 64);
    const glm::dmat4 M = cam.clip_from_world();
    auto vert = [&](glm::dvec3 p) {
      DrawVertex v;
      const glm::dvec4 c = M * glm::dvec4(p, 1.0);
      v.clip = glm::vec4(float(c.x), float(c.y), float(c.z), float(c.w));
      v.world = glm::vec3(p);
      v.normal = glm::vec3(0, 0, 1);
      v.uv = glm::vec2(0);
      return v;
    };
    const glm::dvec3 o{0.13, 0.21, -0.17};  // off-centre so no edge passes through the eye
    for (int axis = 0; axis < 3; ++axis)
      for (int side = -1; side <= 1; side += 2) {
        glm::dvec3 c[4];
        for (int k = 0; k < 4; ++k) {
          const double u = (k == 1 || k == 2) ? 1 : -1, w = (k >= 2) ? 1 : -1;
          glm::dvec3 p;
          p[axis] = side;
          p[(axis + 1) % 3] = u;
          p[(axis + 2) % 3] = w;
          c[k] = p + o;
        }
        add_batch(list, {vert(c[0]), vert(c[1]), vert(c[2]), vert(c[0]), vert(c[2]), vert(c[3])},
                  std::uint16_t(1 + axis * 2 + (side > 0)));
      }
    const Image<std::uint16_t> cov = synmov::rasterize_coverage(list);
    CHECK(count_equal(cov, 1) == 96 * 64);
  }

  TEST_CASE("shading: ambient-only colour equals linear_to_srgb8(albedo * ambient)") {
    DrawList list = empty_list(16, 16);
    list.materials[0].albedo = glm::vec3(0.2f, 0.5f, 0.9f);
    list.ambient = glm::vec3(0.7f, 0.3f, 1.0f);
    add_window_tri(list, {0, 0}, {16, 0}, {0, 16}, 1);
    const synmov::FrameBuffers fb =
        synmov::make_software_renderer()->render(list, {synmov::kChannelRgb, 1});
    CHECK(fb.rgb.at(2, 13, 0) == synmov::linear_to_srgb8(0.2f * 0.7f));
    CHECK(fb.rgb.at(2, 13, 1) == synmov::linear_to_srgb8(0.5f * 0.3f));
    CHECK(fb.rgb.at(2, 13, 2) == synmov::linear_to_srgb8(0.9f * 1.0f));
    CHECK(fb.rgb.at(15, 0, 0) == 0);  // outside: black
  }

  TEST_CASE("shading: a light in front lights both faces, seen from either side") {
    for (int winding = 0; winding < 2; ++winding) {
      DrawList list = empty_list(16, 16);
      list.ambient = glm::vec3(0.0f);
      list.materials[0].albedo = glm::vec3(1.0f);
      // Light on the viewer's side (window z toward 0); the vertex normal points away from the
      // light (+z), so only the flip for back-facing triangles can light the back face.
      list.lights.push_back({glm::vec3(8, 8, -4), glm::vec3(0.5f), glm::vec3(1, 0, 0)});
      if (winding == 0)
        add_window_tri(list, {0, 0}, {16, 0}, {0, 16}, 1);  // counter-clockwise: front
      else
        add_window_tri(list, {0, 0}, {0, 16}, {16, 0}, 1);  // clockwise: back
      for (DrawVertex& v : list.vertices) v.normal = glm::vec3(0, 0, winding == 0 ? -1 : 1);
      const synmov::FrameBuffers fb =
          synmov::make_software_renderer()->render(list, {synmov::kChannelRgb, 1});
      CHECK(fb.rgb.at(3, 12, 0) > 0);
    }
  }

  TEST_CASE("the built-in museum renders identically with 1 and 3 threads from every camera") {
    const synmov::Scene museum = synmov::builtin_museum();
    const synmov::StaticGeometry statics = synmov::build_static_geometry(museum);
    REQUIRE(!museum.cameras.empty());
    auto r = synmov::make_software_renderer();
    for (const synmov::Camera& cam : museum.cameras) {
      const DrawList list = synmov::make_draw_list(museum, statics, {}, {}, cam.resized(320, 240));
      const synmov::FrameBuffers a = r->render(list, {kAll, 1});
      const synmov::FrameBuffers b = r->render(list, {kAll, 3});
      CHECK(synmov::sha256_hex(a.rgb) == synmov::sha256_hex(b.rgb));
      CHECK(synmov::sha256_hex(a.window_depth) == synmov::sha256_hex(b.window_depth));
      CHECK(synmov::sha256_hex(a.object) == synmov::sha256_hex(b.object));
      int covered = 0;
      for (auto v : a.object.pixels) covered += v != 0;
      CHECK(covered > 320 * 240 / 2);  // a camera inside the museum sees mostly walls and floor
    }
  }

  TEST_CASE("shading: the sRGB encode equals linear_to_srgb8 at and beside every step") {
    // One pixel per value, lit by ambient 1 only, so the linear colour is the albedo exactly.
    std::vector<float> values;
    for (int k = 1; k < 256; ++k) {
      std::uint32_t lo = 0, hi = 0x3f800000u;  // smallest float encoding to >= k, by bisection
      while (hi - lo > 1) {
        const std::uint32_t mid = lo + (hi - lo) / 2;
        float x;
        std::memcpy(&x, &mid, sizeof x);
        (synmov::linear_to_srgb8(x) >= k ? hi : lo) = mid;
      }
      float t;
      std::memcpy(&t, &hi, sizeof t);
      values.push_back(t);
      values.push_back(std::nextafter(t, 0.0f));
    }
    synmov::RandomStream rng(17, 0, 0);
    while (values.size() < 64 * 16) values.push_back(float(std::pow(rng.uniform(), 3.0)));
    DrawList list = empty_list(64, 16);
    list.ambient = glm::vec3(1.0f);
    list.materials.clear();
    for (std::size_t i = 0; i < values.size(); ++i) {
      const int px = int(i % 64), py = int(i / 64);
      list.materials.push_back({glm::vec3(values[i]), -1});
      const glm::dvec2 a{px, py}, b{px + 1, py}, c{px + 1, py + 1}, d{px, py + 1};
      add_batch(list,
                {window_vertex(list, a.x, a.y), window_vertex(list, b.x, b.y),
                 window_vertex(list, c.x, c.y), window_vertex(list, a.x, a.y),
                 window_vertex(list, c.x, c.y), window_vertex(list, d.x, d.y)},
                1, 0, int(i));
    }
    const synmov::FrameBuffers fb =
        synmov::make_software_renderer()->render(list, {synmov::kChannelRgb, 1});
    int wrong = 0;
    for (std::size_t i = 0; i < values.size(); ++i) {
      const int px = int(i % 64), py = int(i / 64);
      wrong += fb.rgb.at(px, out_row(list, py), 1) != synmov::linear_to_srgb8(values[i]);
    }
    CHECK(wrong == 0);
  }

  TEST_CASE("vertices at the eye (w = 0) or with a w so small that 1/w overflows draw nothing") {
    DrawList list = empty_list(16, 16);
    add_window_tri(list, {1, 1}, {10, 1}, {5, 10}, 1);
    list.vertices[0].clip = glm::vec4(0.0f);                        // x = y = z = w = 0
    list.vertices[1].clip = glm::vec4(0.0f, 0.0f, 1e-40f, 1e-40f);  // 1 / w = inf
    const synmov::FrameBuffers fb = synmov::make_software_renderer()->render(list, {kAll, 1});
    CHECK(count_equal(fb.object, 0) == 16 * 16);
  }

  TEST_CASE("the SIMD and the baseline kernels give the same bits") {
    const synmov::Camera cam = test_camera(250, 190);
    const DrawList list = random_scene(cam, 3000, 321);
    synmov::SoftwareRasterConfig simd, plain;
    plain.use_simd = false;
    const synmov::FrameBuffers a = synmov::make_software_renderer(simd)->render(list, {kAll, 2});
    const synmov::FrameBuffers b = synmov::make_software_renderer(plain)->render(list, {kAll, 2});
    CHECK(synmov::sha256_hex(a.rgb) == synmov::sha256_hex(b.rgb));
    CHECK(synmov::sha256_hex(a.depth) == synmov::sha256_hex(b.depth));
    CHECK(synmov::sha256_hex(a.window_depth) == synmov::sha256_hex(b.window_depth));
    CHECK(synmov::sha256_hex(a.object) == synmov::sha256_hex(b.object));
    CHECK(synmov::sha256_hex(synmov::rasterize_coverage(list, 1, simd)) ==
          synmov::sha256_hex(synmov::rasterize_coverage(list, 1, plain)));
  }
  TEST_CASE("light window: exactly 0 at and beyond the radius, no change as the radius grows") {
    DrawList list = lit_floor();
    const glm::vec3 at(32.0f, 32.0f, 10.5f);  // 10 pixels above the floor (z = 0.5)
    const double radius = 25.0;
    list.lights.push_back(
        {at, glm::vec3(1.0f), glm::vec3(1, 0, 0), float(1.0 / (radius * radius))});
    for (const bool simd : {true, false}) {
      const synmov::FrameBuffers fb = render_rgb(list, simd);
      int dark = 0, lit = 0;
      for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
          // World position of output pixel (x, y): window (x + 0.5, 63 - y + 0.5).
          const double dx = x + 0.5 - at.x, dy = (63 - y) + 0.5 - at.y, dz = 0.5 - at.z;
          const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
          const int v = fb.rgb.at(x, y, 0);
          // Margins: interpolated positions are off by rounding only (1e-5 relative); at
          // 0.98 R the window still leaves several sRGB levels.
          if (d >= radius * (1.0 + 1e-5)) {
            CHECK(v == 0);
            ++dark;
          } else if (d <= radius * 0.98) {
            CHECK(v > 0);
            ++lit;
          }
        }
      CHECK(dark > 500);
      CHECK(lit > 1000);
    }
    // A radius so large that (d / R)^4 vanishes next to 1 in float gives exactly the frame
    // without a window (inv_radius2 = 0).
    DrawList far = list, none = list;
    far.lights[0].inv_radius2 = float(1.0 / (1.0e4 * 1.0e4));
    none.lights[0].inv_radius2 = 0.0f;
    CHECK(render_rgb(far).rgb.pixels == render_rgb(none).rgb.pixels);
    CHECK(render_rgb(far, false).rgb.pixels == render_rgb(none).rgb.pixels);
    // ... while a finite radius does dim it.
    CHECK(render_rgb(list).rgb.pixels != render_rgb(none).rgb.pixels);
  }

  TEST_CASE("baked light: chart visibility is sampled bilinearly; V = 0 leaves exactly ambient") {
    std::vector<synmov::LightmapChart> charts(3);
    for (synmov::LightmapChart& c : charts) {
      c.width = 2;
      c.height = 1;
      c.indirect.assign(2, glm::vec3(0.0f));
    }
    charts[0].visible = {0x2u, 0x2u};  // light 0 reaches neither texel (light 1 both)
    charts[1].visible = {0x1u, 0x0u};  // light 0 reaches texel 0 only
    charts[2].visible = {0x1u, 0x1u};  // light 0 reaches both
    for (synmov::LightmapChart& c : charts)
      c.any_visible = std::uint16_t(c.visible[0] | c.visible[1]);
    auto frame = [&](int chart, float ambient, bool simd) {
      DrawList list = lit_floor(chart);
      list.charts = &charts;
      list.ambient = glm::vec3(ambient);
      list.materials[0].albedo = glm::vec3(0.8f, 0.6f, 0.4f);
      list.lights.push_back(
          {glm::vec3(32.0f, 32.0f, 1000.0f), glm::vec3(0.9f), glm::vec3(1, 0, 0), 0.0f});
      return render_rgb(list, simd).rgb;
    };
    for (const bool simd : {true, false}) {
      CAPTURE(simd);
      // Not visible: black with ambient 0, exactly albedo * ambient with ambient 0.2.
      const Image<std::uint8_t> none0 = frame(0, 0.0f, simd), none = frame(0, 0.2f, simd);
      for (auto v : none0.pixels) CHECK(v == 0);
      int wrong = 0;
      for (int i = 0; i < 64 * 64; ++i)
        for (int c = 0; c < 3; ++c)
          wrong += none.pixels[3 * i + c] !=
                   synmov::linear_to_srgb8(glm::vec3(0.8f, 0.6f, 0.4f)[c] * 0.2f);
      CHECK(wrong == 0);
      // Half visible: between none and all, falling from the visible texel (left) to the other.
      const Image<std::uint8_t> half = frame(1, 0.2f, simd), all = frame(2, 0.2f, simd);
      int between = 0, outside = 0;
      for (std::size_t i = 0; i < half.pixels.size(); ++i) {
        outside += half.pixels[i] < none.pixels[i] || half.pixels[i] > all.pixels[i];
        between += half.pixels[i] > none.pixels[i] && half.pixels[i] < all.pixels[i];
      }
      CHECK(outside == 0);
      CHECK(between > 64 * 64);
      for (int y = 0; y < 64; y += 9) {
        // V = 1 - x / 64 at window x: near `all` on the left, near `none` on the right.
        CHECK(all.at(1, y, 0) - half.at(1, y, 0) < half.at(1, y, 0) - none.at(1, y, 0));
        CHECK(all.at(62, y, 0) - half.at(62, y, 0) > half.at(62, y, 0) - none.at(62, y, 0));
        for (int x = 0; x + 1 < 64; ++x) CHECK(half.at(x, y, 0) >= half.at(x + 1, y, 0));
      }
    }
    // Indirect light adds to ambient (bilinear too): a chart with indirect 0.3 everywhere and
    // no visible light is albedo * (0.2 + 0.3) up to the weights' rounding.
    charts[0].indirect.assign(2, glm::vec3(0.3f));
    const Image<std::uint8_t> ind = frame(0, 0.2f, true);
    CHECK(ind.pixels == frame(0, 0.2f, false).pixels);
    for (int i = 0; i < 64 * 64; i += 7)
      CHECK(std::abs(int(ind.pixels[3 * i]) - int(synmov::linear_to_srgb8(0.8f * 0.5f))) <= 1);
  }

  TEST_CASE(
      "baked light: light_factor 0 removes a light exactly; lights from 16 on are not baked") {
    const synmov::Camera cam = test_camera(160, 120);
    DrawList list = random_scene(cam, 600, 5);
    list.lights[0].inv_radius2 = float(1.0 / (9.0 * 9.0));
    for (DrawBatch& b : list.batches) b.light_factor[1] = 0.0f;
    DrawList only0 = list;
    only0.lights.resize(1);
    for (const bool simd : {true, false}) {
      CHECK(render_rgb(list, simd, 2).rgb.pixels == render_rgb(only0, true, 1).rgb.pixels);
    }
    // A partial factor dims the light (and never brightens).
    DrawList half = list;
    for (DrawBatch& b : half.batches) b.light_factor[0] = 0.5f;
    const Image<std::uint8_t> h = render_rgb(half).rgb, full = render_rgb(list).rgb;
    int dimmer = 0, brighter = 0;
    for (std::size_t i = 0; i < h.pixels.size(); ++i) {
      dimmer += h.pixels[i] < full.pixels[i];
      brighter += h.pixels[i] > full.pixels[i];
    }
    CHECK(brighter == 0);
    CHECK(dimmer > 1000);
    // 17 lights, every factor 0: only light 16 (no factor, V = 1) is left.
    DrawList many = list;
    many.lights.resize(17, list.lights[1]);
    many.lights[16] = list.lights[0];
    for (DrawBatch& b : many.batches) b.light_factor.fill(0.0f);
    DrawList last = list;
    last.lights.resize(1);
    CHECK(render_rgb(many).rgb.pixels == render_rgb(last).rgb.pixels);
    CHECK(render_rgb(many, false).rgb.pixels == render_rgb(last).rgb.pixels);
  }

  TEST_CASE(
      "baked light: charts, factors, indirect and windows give the same bits in every kernel") {
    const synmov::Camera cam = test_camera(250, 190);
    DrawList list = random_scene(cam, 2500, 77);
    synmov::RandomStream rng(78, 0, 0);
    std::vector<synmov::LightmapChart> charts(5);
    for (synmov::LightmapChart& c : charts) {
      c.width = 1 + int(rng.uniform() * 9);
      c.height = 1 + int(rng.uniform() * 9);
      for (int t = 0; t < c.width * c.height; ++t) {
        c.visible.push_back(std::uint16_t(rng.uniform() * 65536.0));
        c.indirect.push_back(glm::vec3(float(0.2 * rng.uniform()), float(0.2 * rng.uniform()),
                                       float(0.2 * rng.uniform())));
        c.any_visible |= c.visible.back();
      }
    }
    list.charts = &charts;
    for (int l = 0; l < 4; ++l)
      list.lights.push_back({glm::vec3(float(rng.uniform(-4, 4)), float(rng.uniform(0, 10)),
                                       float(rng.uniform(-2, 3))),
                             glm::vec3(float(rng.uniform(1, 5))), glm::vec3(1, 0.1f, 0.05f),
                             float(1.0 / std::pow(rng.uniform(2.0, 12.0), 2.0))});
    for (std::size_t b = 0; b < list.batches.size(); ++b) {
      DrawBatch& batch = list.batches[b];
      if (b % 3 == 0) {
        batch.chart = int(b / 3 % charts.size());
        const synmov::LightmapChart& c = charts[batch.chart];
        for (std::uint32_t i = 0; i < batch.index_count; ++i)
          list.vertices[list.indices[batch.first_index + i]].lightmap = glm::vec2(
              float(rng.uniform(-1.0, c.width + 1.0)), float(rng.uniform(-1.0, c.height + 1.0)));
      } else {
        for (float& f : batch.light_factor) f = rng.uniform() < 0.3 ? 0.0f : float(rng.uniform());
        batch.indirect = glm::vec3(float(0.1 * rng.uniform()));
      }
    }
    synmov::SoftwareRasterConfig simd, plain;
    plain.use_simd = false;
    const synmov::FrameBuffers a = synmov::make_software_renderer(simd)->render(list, {kAll, 1});
    const synmov::FrameBuffers b = synmov::make_software_renderer(plain)->render(list, {kAll, 3});
    CHECK(synmov::sha256_hex(a.rgb) == synmov::sha256_hex(b.rgb));
    int lit = 0;
    for (auto v : a.rgb.pixels) lit += v > 0;
    CHECK(lit > 250 * 190);
  }

  TEST_CASE("labels: 50 exactly where the colour is darker than with nobody there by the rule") {
    // A floor, a person-sized box, three lights with windows: one strong (its shadow darkens by
    // far more than 10 %), one faint (far less than 10 %), one in between.
    synmov::Scene scene;
    scene.ambient = glm::vec3(0.03f);
    synmov::StaticGeometry statics;
    synmov::Mesh floor;
    floor.name = "floor";
    floor.object_id = 1;
    floor.positions = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
    floor.normals.assign(4, glm::vec3(0, 0, 1));
    floor.indices = {0, 1, 2, 0, 2, 3};
    statics.meshes.push_back(floor);
    statics.materials.push_back({glm::vec3(0.6f), -1});
    auto light = [](glm::dvec3 at, float intensity, double radius) {
      synmov::PointLight l;
      l.position = at;
      l.intensity = glm::vec3(intensity);
      l.quadratic = 0.05f;
      l.radius = radius;
      return l;
    };
    scene.lights.push_back(light({-3.0, 0.0, 4.0}, 20.0f, 30.0));
    scene.lights.push_back(light({3.0, 0.0, 4.0}, 0.05f, 30.0));
    scene.lights.push_back(light({0.0, 3.0, 3.0}, 3.0f, 12.0));
    const std::vector<synmov::Mesh> casters{box({-0.4, -0.4, 0.0}, {0.4, 0.4, 1.7}, 3)};
    const std::vector<synmov::Material> materials{{glm::vec3(0.8f, 0.7f, 0.6f), -1}};
    synmov::Camera cam;
    cam.width = 200;
    cam.height = 150;
    cam.fx = cam.fy = 180;
    cam.cx = 99.5;
    cam.cy = 74.5;
    cam.look_at({0, -6, 4}, {0, 0, 0});
    DrawList list = synmov::make_draw_list(scene, statics, casters, materials, cam);
    const synmov::ShadowVolumes volumes = synmov::build_shadow_volumes(casters, list.lights, cam);
    list.shadows = &volumes;
    DrawList nobody = list;
    nobody.shadows = nullptr;
    const synmov::ChannelMask ch = synmov::kChannelRgb | synmov::kChannelInstance |
                                   synmov::kChannelLabels | synmov::kChannelShadow;
    synmov::SoftwareRasterConfig plain;
    plain.use_simd = false;
    const synmov::FrameBuffers fb = synmov::make_software_renderer()->render(list, {ch, 1});
    const synmov::FrameBuffers fp = synmov::make_software_renderer(plain)->render(list, {ch, 2});
    CHECK(fb.labels.pixels == fp.labels.pixels);
    CHECK(fb.shadow.pixels == fp.shadow.pixels);
    CHECK(fb.rgb.pixels == fp.rgb.pixels);
    // Labels alone (no RGB) are the same labels.
    const synmov::FrameBuffers lo =
        synmov::make_software_renderer()->render(list, {synmov::kChannelLabels, 2});
    CHECK(lo.labels.pixels == fb.labels.pixels);
    CHECK(lo.rgb.empty());
    CHECK(lo.shadow.empty());
    const Image<std::uint8_t> free = render_rgb(nobody).rgb;
    int labelled = 0, surely_dark = 0, stencil_not_dark = 0;
    for (std::size_t i = 0; i < fb.labels.pixels.size(); ++i) {
      if (fb.instance.pixels[i] != 0) {
        CHECK(fb.labels.pixels[i] == 255);
        continue;
      }
      // The bytes bound the clamped linear sums: Sc (with shadows) and Sf (nobody there).
      double c_lo, c_hi, f_lo, f_hi;
      linear_sum_bounds(fb.rgb, i, c_lo, c_hi);
      linear_sum_bounds(free, i, f_lo, f_hi);
      const double keep = double(synmov::kShadowKeepShare);
      const bool darker = c_hi <= keep * f_lo * (1 - 1e-6);     // surely Sc <= 0.9 Sf
      const bool not_darker = c_lo > keep * f_hi * (1 + 1e-6);  // surely Sc > 0.9 Sf
      if (fb.labels.pixels[i] == 50) {
        ++labelled;
        CHECK(!not_darker);
        CHECK(fb.shadow.pixels[i] != 0);
      } else {
        CHECK(fb.labels.pixels[i] == 0);
        CHECK(!darker);
        CHECK(fb.shadow.pixels[i] == 0);
        stencil_not_dark += fb.shadow_stencil.pixels[i] != 0;
      }
      surely_dark += darker;
    }
    MESSAGE("labelled " << labelled << ", surely darker " << surely_dark
                        << ", in the stencil but not darker " << stencil_not_dark);
    CHECK(labelled > 200);
    CHECK(surely_dark > 200);
    CHECK(stencil_not_dark > 50);  // the faint light's shadow is in the mask, not labelled
  }
}
