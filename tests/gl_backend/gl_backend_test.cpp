// Pins the GL backend's conventions: clear values, orientation (row 0 = top), exact 24-bit
// depth read-back, metric depth = clip w, the sRGB encode equal to synmov::linear_to_srgb8,
// submission order on equal depths, ids per batch, texture addressing and input errors.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <thread>

#include "synmov/gl_backend.h"
#include "synmov/lib.h"

namespace {

using synmov::DrawList;
using synmov::DrawVertex;

constexpr synmov::ChannelMask kAll =
    synmov::kChannelRgb | synmov::kChannelDepth | synmov::kChannelInstance | synmov::kChannelObject;

// One renderer for the whole test binary: llvmpipe's screen is per process anyway.
synmov::Renderer& gl() {
  static std::unique_ptr<synmov::Renderer> r = synmov::make_gl_renderer();
  return *r;
}

DrawList empty_list(int w, int h) {
  DrawList list;
  list.width = w;
  list.height = h;
  list.materials.push_back({});
  return list;
}

// Appends a screen-aligned rectangle [x0, x1) x [y0, y1) in pixels (row 0 = top) at camera depth
// z (metres, clip w), as two triangles of one batch, normal facing the camera (-z world here,
// world = camera frame), world position = camera-frame point.
void add_rect(DrawList& list, const synmov::Camera& cam, double x0, double y0, double x1, double y1,
              double z, int material, std::uint16_t object, std::uint16_t instance) {
  const std::uint32_t base = std::uint32_t(list.vertices.size());
  // Counter-clockwise as seen by the camera (the mesh convention for a normal facing it).
  const double xs[4] = {x0, x0, x1, x1}, ys[4] = {y0, y1, y1, y0};
  for (int i = 0; i < 4; ++i) {
    // Pixel edge (x, y) is pixel-centre coordinate (x - 0.5, y - 0.5).
    const glm::dvec3 p{(xs[i] - 0.5 - cam.cx) / cam.fx * z, (ys[i] - 0.5 - cam.cy) / cam.fy * z, z};
    const glm::dvec4 c = cam.to_clip(p);
    DrawVertex v;
    v.clip = glm::vec4(c);
    v.world = glm::vec3(p);
    v.normal = glm::vec3(0, 0, -1);
    v.uv = glm::vec2(float(xs[i] == x1), float(ys[i] == y1));
    list.vertices.push_back(v);
  }
  synmov::DrawBatch b;
  b.first_index = std::uint32_t(list.indices.size());
  b.index_count = 6;
  b.material = material;
  b.object_id = object;
  b.instance_id = instance;
  for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) list.indices.push_back(base + i);
  list.batches.push_back(b);
}

synmov::Camera camera(int w, int h) {
  synmov::Camera cam;
  cam.width = w;
  cam.height = h;
  cam.fx = cam.fy = 0.8 * w;
  cam.cx = (w - 1) / 2.0;
  cam.cy = (h - 1) / 2.0;
  cam.near = 0.05;
  return cam;
}

}  // namespace

TEST_SUITE("gl_backend") {
  TEST_CASE("renderer is named gl and describes llvmpipe") {
    CHECK(gl().name() == "gl");
    CHECK(synmov::gl_renderer_description(gl()).find("llvmpipe") != std::string::npos);
  }

  TEST_CASE("empty frame holds the clear values and only requested channels") {
    const DrawList list = empty_list(17, 9);
    synmov::FrameBuffers fb = gl().render(list, {kAll, 1});
    REQUIRE(fb.rgb.width == 17);
    REQUIRE(fb.rgb.height == 9);
    REQUIRE(fb.rgb.channels == 3);
    for (auto v : fb.rgb.pixels) CHECK(v == 0);
    for (float d : fb.depth.pixels) CHECK(d == std::numeric_limits<float>::infinity());
    for (auto d : fb.window_depth.pixels) CHECK(d == 0xffffffu);
    for (auto i : fb.instance.pixels) CHECK(i == 0);
    for (auto i : fb.object.pixels) CHECK(i == 0);
    fb = gl().render(list, {synmov::kChannelObject, 1});
    CHECK(fb.rgb.empty());
    CHECK(fb.depth.empty());
    CHECK(fb.window_depth.empty());
    CHECK(fb.instance.empty());
    CHECK(fb.object.width == 17);
  }

  TEST_CASE("row 0 of the output is the top of the image") {
    const synmov::Camera cam = camera(32, 24);
    DrawList list = empty_list(32, 24);
    add_rect(list, cam, 0, 0, 8, 4, 2.0, 0, 7, 0);  // top-left 8x4 pixels
    const synmov::FrameBuffers fb = gl().render(list, {kAll, 1});
    int covered = 0;
    for (int y = 0; y < 24; ++y)
      for (int x = 0; x < 32; ++x) {
        const bool inside = x < 8 && y < 4;
        CHECK(fb.object.at(x, y) == (inside ? 7 : 0));
        covered += fb.object.at(x, y) != 0;
      }
    CHECK(covered == 32);
  }

  TEST_CASE("24-bit window depth is rint(float(d * 16777215.0f)), d = z_c * (1 / w_c)") {
    // Fronto-parallel rectangles: every vertex has the same window depth, the plane equation
    // is constant, so the stored value is llvmpipe's conversion of one known float. Measured
    // against Mesa 22.3: draw computes d = z_c * (1.0f / w_c) (a reciprocal, then a multiply;
    // zc / wc differs in the last bit for some z) and lp_build_clamped_float_to_unsigned_norm
    // (24 = mantissa + 1 bits) multiplies by 16777215.0f in float and rounds half to even.
    // Rounding d / w or the exact product d * 0xffffff half-up differs from it for some z.
    const synmov::Camera cam = camera(16, 16);
    int mismatches = 0;
    for (int i = 0; i < 64; ++i) {
      DrawList list = empty_list(16, 16);
      const double z = 0.06 * std::pow(1.17, i);
      add_rect(list, cam, 0, 0, 16, 16, z, 0, 1, 0);
      const synmov::FrameBuffers fb = gl().render(list, {synmov::kChannelDepth, 1});
      const float zc = float(z - cam.near), wc = float(z);
      volatile float one = 1.0f;  // keep the reciprocal a separate rounding
      const float d = zc * (one / wc);
      const float scaled = d * 16777215.0f;
      const auto expected = std::uint32_t(std::nearbyint(scaled));  // half to even
      if (fb.window_depth.at(5, 7) != expected) {
        ++mismatches;
        MESSAGE("z=" << z << " got " << fb.window_depth.at(5, 7) << " expected " << expected);
      }
      CHECK(fb.depth.at(5, 7) == doctest::Approx(wc).epsilon(1e-6));
    }
    CHECK(mismatches == 0);
  }

  TEST_CASE("the sRGB encode equals linear_to_srgb8 for every output byte") {
    // 256 rectangles lit by ambient only (no lights): colour = albedo * ambient exactly, in
    // float, so the shader's table encode must reproduce linear_to_srgb8 bit for bit. Albedos
    // sit on and beside each encode threshold.
    const synmov::Camera cam = camera(64, 64);
    DrawList list = empty_list(64, 64);
    list.ambient = glm::vec3(1.0f);
    list.materials.clear();
    for (int k = 0; k < 256; ++k) {
      // Linear value near the middle of byte k's interval and one just below its threshold.
      const double s = (k + (k % 2 ? 0.5 : -0.4999)) / 255.0;
      const double lin = s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
      const float a = float(std::clamp(lin, 0.0, 1.0));
      list.materials.push_back(
          {glm::vec3(a, std::nextafter(a, 0.0f), std::nextafter(a, 2.0f)), -1});
      add_rect(list, cam, (k % 16) * 4, (k / 16) * 4, (k % 16) * 4 + 4, (k / 16) * 4 + 4, 1.0, k, 1,
               0);
    }
    const synmov::FrameBuffers fb = gl().render(list, {synmov::kChannelRgb, 1});
    int wrong = 0;
    for (int k = 0; k < 256; ++k) {
      const glm::vec3 a = list.materials[k].albedo;
      const int x = (k % 16) * 4 + 1, y = (k / 16) * 4 + 1;
      for (int c = 0; c < 3; ++c)
        if (fb.rgb.at(x, y, c) != synmov::linear_to_srgb8(a[c])) ++wrong;
    }
    CHECK(wrong == 0);
  }

  TEST_CASE("the sRGB encode is exact at the ends of its table") {
    // Near 1 (bytes 254 and 255, the last table bucket) and near 0 (the first threshold and the
    // 2^-13 cut below which everything encodes to 0), 64 values each spaced in float steps.
    const synmov::Camera cam = camera(32, 32);
    DrawList list = empty_list(32, 32);
    list.ambient = glm::vec3(1.0f);
    list.materials.clear();
    std::vector<float> values;
    const float lo = 1.0f / 8192.0f;
    // From the float below 1 down to 0.994 (bytes 255 and 254 meet near 0.9957).
    for (int i = 0; i < 48; ++i) values.push_back(std::nextafter(1.0f, 0.0f) - 1.25e-4f * i);
    for (int i = 0; i < 8; ++i) values.push_back(lo * (1.0f + 0.1f * i));
    for (int i = 0; i < 8; ++i) values.push_back(std::nextafter(lo, 0.0f) * (1.0f - 0.01f * i));
    for (std::size_t k = 0; k < values.size(); ++k) {
      list.materials.push_back({glm::vec3(values[k]), -1});
      add_rect(list, cam, (k % 8) * 4, (k / 8) * 4, (k % 8) * 4 + 4, (k / 8) * 4 + 4, 1.0, int(k),
               1, 0);
    }
    const synmov::FrameBuffers fb = gl().render(list, {synmov::kChannelRgb, 1});
    int wrong = 0;
    for (std::size_t k = 0; k < values.size(); ++k)
      if (fb.rgb.at(int(k % 8) * 4 + 1, int(k / 8) * 4 + 1, 0) !=
          synmov::linear_to_srgb8(values[k])) {
        ++wrong;
        MESSAGE("value " << values[k] << " got "
                         << int(fb.rgb.at(int(k % 8) * 4 + 1, int(k / 8) * 4 + 1, 0))
                         << " expected " << int(synmov::linear_to_srgb8(values[k])));
      }
    CHECK(wrong == 0);
  }

  TEST_CASE("equal depths keep the first batch drawn, a nearer later batch wins") {
    const synmov::Camera cam = camera(16, 16);
    DrawList list = empty_list(16, 16);
    add_rect(list, cam, 0, 0, 16, 16, 3.0, 0, 1, 11);
    add_rect(list, cam, 0, 0, 16, 16, 3.0, 0, 2, 12);  // same depth: loses
    add_rect(list, cam, 4, 4, 8, 8, 2.0, 0, 3, 13);    // nearer: wins
    const synmov::FrameBuffers fb = gl().render(list, {kAll, 1});
    CHECK(fb.object.at(0, 0) == 1);
    CHECK(fb.instance.at(0, 0) == 11);
    CHECK(fb.object.at(5, 5) == 3);
    CHECK(fb.instance.at(5, 5) == 13);
    CHECK(fb.depth.at(5, 5) == doctest::Approx(2.0).epsilon(1e-6));
  }

  TEST_CASE("textures are sampled nearest with repeat, row 0 at v = 0") {
    const synmov::Camera cam = camera(8, 8);
    DrawList list = empty_list(8, 8);
    list.ambient = glm::vec3(1.0f);
    std::vector<synmov::Image<std::uint8_t>> textures(1, synmov::Image<std::uint8_t>(2, 2, 3));
    // Texel (i, j) gets red = 60 + 40 i, green = 60 + 40 j.
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        textures[0].at(i, j, 0) = std::uint8_t(60 + 40 * i);
        textures[0].at(i, j, 1) = std::uint8_t(60 + 40 * j);
      }
    list.textures = &textures;
    list.materials[0] = {glm::vec3(1.0f), 0};
    add_rect(list, cam, 0, 0, 8, 8, 1.0, 0, 1, 0);
    // Let uv run over [0, 2] so the texture repeats twice across the image.
    for (DrawVertex& v : list.vertices) v.uv *= 2.0f;
    const synmov::FrameBuffers fb = gl().render(list, {synmov::kChannelRgb, 1});
    // Pixel x covers u in [x/4, (x+1)/4): texel i = floor(u * 2) mod 2 = (x / 2) % 2.
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        CHECK(fb.rgb.at(x, y, 0) == 60 + 40 * ((x / 2) % 2));
        CHECK(fb.rgb.at(x, y, 1) == 60 + 40 * ((y / 2) % 2));
      }
  }

  TEST_CASE("a light adds Lambert irradiance with attenuation on top of ambient") {
    const synmov::Camera cam = camera(9, 9);
    DrawList list = empty_list(9, 9);
    list.materials[0] = {glm::vec3(0.5f), -1};
    list.ambient = glm::vec3(0.1f);
    // Light 1 m in front of the plane z = 2 on the optical axis: at the centre pixel n.L = 1,
    // d = 1, attenuation 1 + 0.5 + 0.25 = 1.75.
    list.lights.push_back({glm::vec3(0, 0, 1), glm::vec3(1.4f), glm::vec3(1.0f, 0.5f, 0.25f)});
    add_rect(list, cam, 0, 0, 9, 9, 2.0, 0, 1, 0);
    const synmov::FrameBuffers fb = gl().render(list, {synmov::kChannelRgb, 1});
    const int expected = synmov::linear_to_srgb8(0.5f * (0.1f + 1.4f / 1.75f));
    CHECK(std::abs(int(fb.rgb.at(4, 4, 0)) - expected) <= 1);
    // Off axis the cosine and distance make it darker.
    CHECK(fb.rgb.at(0, 0, 0) < fb.rgb.at(4, 4, 0));
  }

  TEST_CASE("a chart with every visibility bit clear renders exactly ambient on its batch") {
    // Two side-by-side rectangles under one light: the left one has a chart whose texels are
    // all unlit (any light bit clear), the right one no chart. The left must be albedo *
    // ambient exactly (indirect 0), the right lit.
    const synmov::Camera cam = camera(16, 8);
    DrawList list = empty_list(16, 8);
    list.materials[0] = {glm::vec3(0.5f, 0.4f, 0.3f), -1};
    list.ambient = glm::vec3(0.2f);
    list.lights.push_back({glm::vec3(0, 0, 1), glm::vec3(2.0f), glm::vec3(1.0f, 0.0f, 0.1f)});
    std::vector<synmov::LightmapChart> charts(1);
    charts[0].width = 4;
    charts[0].height = 3;
    charts[0].visible.assign(12, 0);
    charts[0].indirect.assign(12, glm::vec3(0.0f));
    list.charts = &charts;
    add_rect(list, cam, 0, 0, 8, 8, 2.0, 0, 1, 0);
    add_rect(list, cam, 8, 0, 16, 8, 2.0, 0, 2, 0);
    list.batches[0].chart = 0;
    for (int i = 0; i < 4; ++i) list.vertices[i].lightmap = list.vertices[i].uv * glm::vec2(4, 3);
    const synmov::FrameBuffers fb = gl().render(list, {synmov::kChannelRgb, 1});
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x)
        for (int c = 0; c < 3; ++c) {
          const float a = list.materials[0].albedo[c];
          CHECK(fb.rgb.at(x, y, c) == synmov::linear_to_srgb8(a * 0.2f));
          CHECK(fb.rgb.at(x + 8, y, c) > synmov::linear_to_srgb8(a * 0.2f));
        }
  }

  TEST_CASE("chart visibility is sampled per texel: unlit texels give ambient, lit ones light") {
    // A 4x1 chart, light 0 reaches texels 0 and 1 only: the left half of the rectangle is lit,
    // and where both bilinear neighbours are unlit (right quarter) V = 0 exactly. The light is
    // in the chart's lights, so this is the per-pixel V, not the per-batch skip.
    const synmov::Camera cam = camera(16, 4);
    DrawList list = empty_list(16, 4);
    list.materials[0] = {glm::vec3(0.5f), -1};
    list.ambient = glm::vec3(0.1f);
    list.lights.push_back({glm::vec3(0, 0, 1), glm::vec3(2.0f), glm::vec3(1.0f, 0.0f, 0.1f)});
    std::vector<synmov::LightmapChart> charts(1);
    charts[0].width = 4;
    charts[0].height = 1;
    charts[0].visible = {1, 1, 0, 0};
    charts[0].indirect.assign(4, glm::vec3(0.0f));
    charts[0].any_visible = 1;
    list.charts = &charts;
    add_rect(list, cam, 0, 0, 16, 4, 2.0, 0, 1, 0);
    list.batches[0].chart = 0;
    for (DrawVertex& v : list.vertices) v.lightmap = v.uv * glm::vec2(4, 1);
    const synmov::FrameBuffers fb = gl().render(list, {synmov::kChannelRgb, 1});
    const int ambient = synmov::linear_to_srgb8(0.5f * 0.1f);
    for (int y = 0; y < 4; ++y) {
      // Pixel x has s = (x + 0.5) / 4 - 0.5 texels: x <= 5 has both neighbours lit (V = 1),
      // x >= 10 both unlit (V = 0).
      for (int x = 0; x <= 5; ++x) CHECK(fb.rgb.at(x, y, 0) > ambient + 20);
      for (int x = 10; x < 16; ++x) CHECK(fb.rgb.at(x, y, 0) == ambient);
    }
  }

  TEST_CASE("a 1x1 chart with the light's bit set renders as a batch without chart") {
    // One texel: the weights are (1, 0, 0, 0) and V = 1 exactly, E = the texel's indirect.
    const synmov::Camera cam = camera(12, 12);
    DrawList list = empty_list(12, 12);
    list.materials[0] = {glm::vec3(0.6f, 0.5f, 0.4f), -1};
    list.ambient = glm::vec3(0.05f);
    list.lights.push_back({glm::vec3(0.3f, -0.2f, 1), glm::vec3(2.0f), glm::vec3(1, 0.1f, 0.2f)});
    add_rect(list, cam, 0, 0, 12, 12, 2.0, 0, 1, 0);
    list.batches[0].indirect = glm::vec3(0.03f, 0.02f, 0.01f);
    const synmov::FrameBuffers plain = gl().render(list, {synmov::kChannelRgb, 1});
    std::vector<synmov::LightmapChart> charts(1);
    charts[0].width = charts[0].height = 1;
    charts[0].visible = {1};
    charts[0].indirect = {glm::vec3(0.03f, 0.02f, 0.01f)};
    charts[0].any_visible = 1;
    list.charts = &charts;
    list.batches[0].chart = 0;
    for (DrawVertex& v : list.vertices) v.lightmap = v.uv;
    const synmov::FrameBuffers charted = gl().render(list, {synmov::kChannelRgb, 1});
    CHECK(synmov::sha256_hex(charted.rgb) == synmov::sha256_hex(plain.rgb));
  }

  TEST_CASE("light_factor 0 removes a light, 1 is the unbaked light") {
    const synmov::Camera cam = camera(20, 20);
    DrawList both = empty_list(20, 20);
    both.materials[0] = {glm::vec3(0.7f, 0.6f, 0.5f), -1};
    both.ambient = glm::vec3(0.04f);
    both.lights.push_back({glm::vec3(-0.5f, 0, 1), glm::vec3(1.5f), glm::vec3(1, 0, 0.3f)});
    both.lights.push_back(
        {glm::vec3(0.5f, 0.2f, 1), glm::vec3(0.9f, 1.2f, 2.0f), glm::vec3(1, 0.2f, 0.1f)});
    add_rect(both, cam, 0, 0, 20, 20, 2.0, 0, 1, 0);
    DrawList only_first = both;
    only_first.lights.pop_back();
    DrawList removed = both;
    removed.batches[0].light_factor[1] = 0.0f;
    DrawList half = both;
    half.batches[0].light_factor[1] = 0.5f;
    const auto rgb = [](const DrawList& l) { return gl().render(l, {synmov::kChannelRgb, 1}).rgb; };
    const synmov::Image<std::uint8_t> a = rgb(only_first), b = rgb(removed), full = rgb(both),
                                      h = rgb(half);
    CHECK(synmov::sha256_hex(a) == synmov::sha256_hex(b));
    CHECK(synmov::sha256_hex(full) != synmov::sha256_hex(a));
    // Half the second light lies between none and all of it, channel by channel.
    int between = 0;
    for (std::size_t i = 0; i < full.pixels.size(); ++i) {
      CHECK(h.pixels[i] >= a.pixels[i]);
      CHECK(h.pixels[i] <= full.pixels[i]);
      between += h.pixels[i] > a.pixels[i] && h.pixels[i] < full.pixels[i];
    }
    CHECK(between > 100);
  }

  TEST_CASE("the radius window gives exactly the colour without the light beyond the radius") {
    // Light 1 m in front of the plane z = 2 with radius 1.3 m: pixels whose point lies farther
    // than the radius from the light must equal the frame without the light bit for bit;
    // those well inside are lit.
    const synmov::Camera cam = camera(32, 32);
    DrawList list = empty_list(32, 32);
    list.materials[0] = {glm::vec3(0.8f), -1};
    list.ambient = glm::vec3(0.1f);
    const double radius = 1.3;
    synmov::ShadingLight light{glm::vec3(0, 0, 1), glm::vec3(3.0f), glm::vec3(1, 0, 0)};
    light.inv_radius2 = float(1.0 / (radius * radius));
    list.lights.push_back(light);
    add_rect(list, cam, 0, 0, 32, 32, 2.0, 0, 1, 0);
    DrawList dark = list;
    dark.lights.clear();
    DrawList unwindowed = list;
    unwindowed.lights[0].inv_radius2 = 0.0f;
    const synmov::FrameBuffers lit = gl().render(list, {synmov::kChannelRgb, 1});
    const synmov::FrameBuffers none = gl().render(dark, {synmov::kChannelRgb, 1});
    const synmov::FrameBuffers open = gl().render(unwindowed, {synmov::kChannelRgb, 1});
    constexpr double kMargin = 0.01;  // metres either side of the radius left unchecked
    int outside = 0, inside = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const glm::dvec3 p{(x - cam.cx) / cam.fx * 2.0, (y - cam.cy) / cam.fy * 2.0, 2.0};
        const double d = glm::length(p - glm::dvec3(0, 0, 1));
        if (d > radius + kMargin) {
          ++outside;
          for (int c = 0; c < 3; ++c) CHECK(lit.rgb.at(x, y, c) == none.rgb.at(x, y, c));
          CHECK(open.rgb.at(x, y, 0) > none.rgb.at(x, y, 0));  // the window did the work
        } else if (d < 0.8 * radius) {
          ++inside;
          CHECK(lit.rgb.at(x, y, 0) > none.rgb.at(x, y, 0));
          CHECK(lit.rgb.at(x, y, 0) <= open.rgb.at(x, y, 0));
        }
      }
    CHECK(outside > 100);
    CHECK(inside > 30);
  }

  TEST_CASE("shadow channels: by-products of the shading, with or without RGB") {
    // A floor lit by one light and a box above it casting a shadow (shadow volumes built by
    // lib). The shadow and label channels must not depend on whether RGB is requested, the
    // raw stencil mask comes back when shadow is asked for, and the shadow channel is a
    // subset of it where the pixel is visibly darker than without the shadow.
    synmov::Scene scene;
    scene.ambient = glm::vec3(0.05f);
    synmov::PointLight pl;
    pl.position = {1.5, 1.0, 5.0};
    pl.intensity = glm::vec3(20.0f);
    pl.constant = 1.0f;
    pl.quadratic = 0.05f;
    scene.lights.push_back(pl);
    synmov::StaticGeometry statics;
    synmov::Mesh floor;
    floor.name = "floor";
    floor.object_id = 1;
    floor.positions = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
    floor.normals.assign(4, glm::vec3(0, 0, 1));
    floor.indices = {0, 1, 2, 0, 2, 3};
    statics.meshes.push_back(floor);
    statics.materials.push_back({glm::vec3(0.6f), -1});
    std::vector<synmov::Mesh> casters(1);
    synmov::Mesh& box = casters[0];
    box.name = "box";
    box.instance_id = 7;
    const glm::vec3 lo(-0.5f, -0.5f, 0.6f), hi(0.5f, 0.5f, 1.4f);
    const glm::vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z},
                            {lo.x, hi.y, lo.z}, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z},
                            {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                             {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    for (const auto& f : faces) {
      const glm::vec3 n = glm::normalize(glm::cross(c[f[1]] - c[f[0]], c[f[2]] - c[f[0]]));
      const std::uint32_t base = std::uint32_t(box.positions.size());
      for (int k = 0; k < 4; ++k) {
        box.positions.push_back(c[f[k]]);
        box.normals.push_back(n);
      }
      for (std::uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) box.indices.push_back(base + k);
    }
    const std::vector<synmov::Material> materials{{glm::vec3(0.8f, 0.7f, 0.6f), -1}};
    synmov::Camera cam = camera(96, 72);
    cam.look_at({0, -6, 4}, {0, 0, 0});
    DrawList list = synmov::make_draw_list(scene, statics, casters, materials, cam);
    const synmov::ShadowVolumes volumes = synmov::build_shadow_volumes(casters, list.lights, cam);
    list.shadows = &volumes;
    const synmov::ChannelMask shadow_only = synmov::kChannelShadow | synmov::kChannelLabels;
    const synmov::FrameBuffers all = gl().render(list, {shadow_only | kAll, 1});
    const synmov::FrameBuffers only = gl().render(list, {shadow_only, 1});
    DrawList unshadowed = list;
    unshadowed.shadows = nullptr;
    const synmov::FrameBuffers bright = gl().render(unshadowed, {synmov::kChannelRgb, 1});
    CHECK(only.rgb.empty());
    CHECK(only.depth.empty());
    CHECK(only.instance.empty());
    REQUIRE(only.shadow.width == 96);
    REQUIRE(only.shadow_stencil.width == 96);
    CHECK(synmov::sha256_hex(only.shadow) == synmov::sha256_hex(all.shadow));
    CHECK(synmov::sha256_hex(only.shadow_stencil) == synmov::sha256_hex(all.shadow_stencil));
    CHECK(synmov::sha256_hex(only.labels) == synmov::sha256_hex(all.labels));
    CHECK(synmov::sha256_hex(only.shadow_instance) == synmov::sha256_hex(all.shadow_instance));
    int shadowed = 0;
    for (int y = 0; y < 72; ++y)
      for (int x = 0; x < 96; ++x) {
        const std::uint16_t s = all.shadow.at(x, y), st = all.shadow_stencil.at(x, y);
        CHECK((s & ~st) == 0);
        if (s != 0) {
          ++shadowed;
          CHECK(all.instance.at(x, y) == 0);  // the box does not shadow itself visibly here
          CHECK(all.labels.at(x, y) == 50);
          CHECK(all.shadow_instance.at(x, y) == 7);
          CHECK(all.rgb.at(x, y, 0) < bright.rgb.at(x, y, 0));
        } else if (all.instance.at(x, y) == 0) {
          CHECK(all.labels.at(x, y) == 0);
        }
      }
    CHECK(shadowed > 100);
    // Without shadow volumes the shadow channels are empty of shadow, and no RGB is returned.
    const synmov::FrameBuffers none = gl().render(unshadowed, {shadow_only, 1});
    CHECK(none.rgb.empty());
    for (std::uint16_t v : none.shadow.pixels) CHECK(v == 0);
    for (std::uint16_t v : none.shadow_stencil.pixels) CHECK(v == 0);
  }

  TEST_CASE("invalid draw lists throw Error naming the problem") {
    DrawList list = empty_list(8, 8);
    list.width = 0;
    CHECK_THROWS_AS(gl().render(list, {kAll, 1}), synmov::Error);
    list = empty_list(8, 8);
    add_rect(list, camera(8, 8), 0, 0, 8, 8, 1.0, 0, 1, 0);
    list.batches[0].material = 5;
    CHECK_THROWS_WITH_AS(gl().render(list, {kAll, 1}), doctest::Contains("material"),
                         synmov::Error);
    list.batches[0].material = 0;
    list.indices[3] = 99;
    CHECK_THROWS_WITH_AS(gl().render(list, {kAll, 1}), doctest::Contains("out of range"),
                         synmov::Error);
    list.indices[3] = 0;
    list.vertices[2].clip.w = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_WITH_AS(gl().render(list, {kAll, 1}), doctest::Contains("non-finite"),
                         synmov::Error);
    list.vertices[2].clip.w = 1.0f;
    list.materials[0].texture = 0;
    CHECK_THROWS_WITH_AS(gl().render(list, {kAll, 1}), doctest::Contains("texture"), synmov::Error);
  }

  TEST_CASE("ids and depth are the same whether or not RGB is rendered") {
    // Without RGB the backend switches to a program without shading; coverage, depth and ids
    // must not notice.
    const synmov::Camera cam = camera(40, 30);
    DrawList list = empty_list(40, 30);
    list.ambient = glm::vec3(0.3f);
    list.lights.push_back({glm::vec3(0, 0, 0.5f), glm::vec3(1.0f), glm::vec3(1, 0, 0)});
    for (int i = 0; i < 12; ++i)
      add_rect(list, cam, 3.0 * i - 2.3, 1.7 * i - 1.1, 3.0 * i + 9.6, 1.7 * i + 14.2,
               1.0 + 0.37 * (i % 5), 0, std::uint16_t(i + 1), std::uint16_t(100 + i));
    const synmov::FrameBuffers all = gl().render(list, {kAll, 1});
    const synmov::FrameBuffers geo = gl().render(
        list, {synmov::kChannelDepth | synmov::kChannelInstance | synmov::kChannelObject, 1});
    CHECK(synmov::sha256_hex(all.object) == synmov::sha256_hex(geo.object));
    CHECK(synmov::sha256_hex(all.instance) == synmov::sha256_hex(geo.instance));
    CHECK(synmov::sha256_hex(all.window_depth) == synmov::sha256_hex(geo.window_depth));
    CHECK(synmov::sha256_hex(all.depth) == synmov::sha256_hex(geo.depth));
    int covered = 0;
    for (auto id : all.object.pixels) covered += id != 0;
    CHECK(covered > 600);
  }

  TEST_CASE("a second renderer, used from another thread, gives the same buffers") {
    const synmov::Camera cam = camera(24, 24);
    DrawList list = empty_list(24, 24);
    add_rect(list, cam, 2, 3, 20, 19, 1.5, 0, 4, 5);
    add_rect(list, cam, 6, 1, 23, 12, 1.2, 0, 6, 7);
    const synmov::FrameBuffers a = gl().render(list, {kAll, 1});
    synmov::FrameBuffers b;
    std::thread worker([&] {
      auto other = synmov::make_gl_renderer();
      b = other->render(list, {kAll, 4});  // RenderOptions::threads is ignored by GL
    });
    worker.join();
    CHECK(synmov::sha256_hex(a.rgb) == synmov::sha256_hex(b.rgb));
    CHECK(synmov::sha256_hex(a.object) == synmov::sha256_hex(b.object));
    CHECK(synmov::sha256_hex(a.window_depth) == synmov::sha256_hex(b.window_depth));
    // The first renderer still works on this thread afterwards.
    CHECK(synmov::sha256_hex(gl().render(list, {kAll, 1}).object) == synmov::sha256_hex(a.object));
  }

  TEST_CASE("more lights than the shader holds are rejected") {
    DrawList list = empty_list(4, 4);
    list.lights.resize(2000, {glm::vec3(0), glm::vec3(1), glm::vec3(1, 0, 0)});
    CHECK_THROWS_WITH_AS(gl().render(list, {kAll, 1}), doctest::Contains("lights"), synmov::Error);
  }

  TEST_CASE("a Gallium driver other than llvmpipe is refused with a clear error") {
    gl();  // the shared renderer exists before the environment is changed
    setenv("GALLIUM_DRIVER", "softpipe", 1);
    CHECK_THROWS_WITH_AS(synmov::make_gl_renderer(), doctest::Contains("GALLIUM_DRIVER=softpipe"),
                         synmov::Error);
    unsetenv("GALLIUM_DRIVER");
    CHECK(gl().render(empty_list(2, 2), {kAll, 1}).object.width == 2);
  }

  TEST_CASE("negative llvmpipe thread counts are rejected") {
    CHECK_THROWS_AS(synmov::make_gl_renderer(-1), synmov::Error);
  }
}
