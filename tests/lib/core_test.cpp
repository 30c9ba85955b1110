// Core lib contract: random streams, sha256, camera projection and clip space, draw list
// culling and input checks, image file round trips.
#include <doctest/doctest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>

#include "synmov/lib.h"

namespace fs = std::filesystem;

namespace {

synmov::Camera test_camera() {
  // Looking along +y from (1, -3, 1.5), tilted down 20 degrees, off-centre principal point.
  synmov::Camera c;
  c.width = 640, c.height = 480;
  c.fx = 500, c.fy = 420, c.cx = 300.25, c.cy = 250.75, c.near = 0.1;
  const double tilt = 20 * std::numbers::pi / 180;
  const glm::dvec3 z(0, std::cos(tilt), -std::sin(tilt)), x(1, 0, 0), y = glm::cross(z, x);
  for (int k = 0; k < 3; ++k) c.R[k][0] = x[k], c.R[k][1] = y[k], c.R[k][2] = z[k];
  c.t = -(c.R * glm::dvec3(1, -3, 1.5));
  return c;
}

synmov::Mesh quad_mesh(const glm::vec3& centre, float half) {
  synmov::Mesh m;
  m.name = "quad";
  m.positions = {centre + glm::vec3(-half, 0, -half), centre + glm::vec3(half, 0, -half),
                 centre + glm::vec3(half, 0, half), centre + glm::vec3(-half, 0, half)};
  m.normals.assign(4, glm::vec3(0, -1, 0));
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

fs::path scratch_dir() {
  const fs::path d = fs::temp_directory_path() / ("synmov_lib_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST_SUITE("lib") {
  TEST_CASE("random streams are a pure function of their key") {
    synmov::RandomStream a(42, 7, 3), b(42, 7, 3), c(42, 7, 4), d(43, 7, 3);
    std::vector<std::uint64_t> va, vb;
    for (int i = 0; i < 100; ++i) va.push_back(a.next_u64());
    // Interleaving draws from another stream does not change b's sequence.
    for (int i = 0; i < 100; ++i) {
      c.next_u64();
      vb.push_back(b.next_u64());
    }
    CHECK(va == vb);
    synmov::RandomStream c2(42, 7, 4), d2(43, 7, 3);
    CHECK(c2.next_u64() != va[0]);
    CHECK(d2.next_u64() != va[0]);
    synmov::RandomStream u(1, 2, 3);
    double sum = 0;
    for (int i = 0; i < 10000; ++i) {
      const double x = u.uniform();
      CHECK(x >= 0.0);
      CHECK(x < 1.0);
      sum += x;
    }
    CHECK(sum / 10000 == doctest::Approx(0.5).epsilon(0.02));
  }

  TEST_CASE("sha256 of \"abc\" is the FIPS 180-2 test vector") {
    const std::uint8_t abc[] = {'a', 'b', 'c'};
    CHECK(synmov::sha256_hex(abc) ==
          "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    CHECK(synmov::sha256_hex(std::span<const std::uint8_t>()) ==
          "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  }

  TEST_CASE("clip coordinates give the pinhole pixel and depth 1 - near / z") {
    const synmov::Camera c = test_camera();
    const glm::dmat4 M = c.clip_from_world();
    for (const glm::dvec3 X :
         {glm::dvec3(1.3, 2.0, 0.4), glm::dvec3(-0.5, 6.0, 2.9), glm::dvec3(2.5, 0.5, 1.0)}) {
      const glm::dvec3 p = c.to_camera(X);
      REQUIRE(p.z > c.near);
      const double u = c.fx * p.x / p.z + c.cx, v = c.fy * p.y / p.z + c.cy;
      const glm::dvec4 clip = c.to_clip(X);
      const glm::dvec4 clip_m = M * glm::dvec4(X, 1.0);
      for (int k = 0; k < 4; ++k) CHECK(clip_m[k] == doctest::Approx(clip[k]).epsilon(1e-12));
      CHECK(clip.w == doctest::Approx(p.z));
      const double win_x = (clip.x / clip.w + 1) * 0.5 * c.width;
      const double win_y = (clip.y / clip.w + 1) * 0.5 * c.height;  // GL, y up
      const double depth = clip.z / clip.w;                         // [0, 1] depth range
      CHECK(win_x == doctest::Approx(u + 0.5).epsilon(1e-12));
      CHECK(win_y == doctest::Approx(c.height - (v + 0.5)).epsilon(1e-12));
      CHECK(depth == doctest::Approx(1.0 - c.near / p.z).epsilon(1e-12));
    }
    // A point on the near plane has depth 0; the camera centre maps to the camera origin.
    const glm::dvec3 o = c.to_camera(c.centre());
    CHECK(glm::length(o) < 1e-12);
  }

  TEST_CASE("Camera::look_at puts the target on the optical axis with image-down towards -z") {
    synmov::Camera c = test_camera();
    const glm::dvec3 eye(1, -4, 2.5), target(3, 2, 0.5);
    c.look_at(eye, target);
    CHECK(glm::length(c.centre() - eye) < 1e-12);
    const glm::dvec3 q = c.to_camera(target);
    CHECK(std::abs(q.x) < 1e-12);
    CHECK(std::abs(q.y) < 1e-12);
    CHECK(q.z == doctest::Approx(glm::length(target - eye)).epsilon(1e-12));
    // A point above the target is up in the image (negative y), and R is a rotation.
    CHECK(c.to_camera(target + glm::dvec3(0, 0, 1)).y < 0);
    CHECK(glm::determinant(c.R) == doctest::Approx(1.0).epsilon(1e-12));
    CHECK_THROWS_WITH_AS(c.look_at(eye, eye), doctest::Contains("coincides"), synmov::Error);
    CHECK_THROWS_WITH_AS(c.look_at(eye, eye + glm::dvec3(0, 0, -2)), doctest::Contains("parallel"),
                         synmov::Error);
  }

  TEST_CASE("Camera::resized keeps the field of view") {
    const synmov::Camera c = test_camera();
    const synmov::Camera r = c.resized(320, 240);
    CHECK(r.width == 320);
    CHECK(r.height == 240);
    // The image edges (pixel -0.5 and W - 0.5) are at the same angles.
    auto angle = [](double px, double cx, double f) { return std::atan((px - cx) / f); };
    CHECK(angle(-0.5, r.cx, r.fx) == doctest::Approx(angle(-0.5, c.cx, c.fx)).epsilon(1e-12));
    CHECK(angle(r.width - 0.5, r.cx, r.fx) ==
          doctest::Approx(angle(c.width - 0.5, c.cx, c.fx)).epsilon(1e-12));
    CHECK(angle(r.height - 0.5, r.cy, r.fy) ==
          doctest::Approx(angle(c.height - 0.5, c.cy, c.fy)).epsilon(1e-12));
    CHECK_THROWS_AS(c.resized(0, 10), synmov::Error);
  }

  TEST_CASE("draw lists skip meshes outside the frustum and reject NaN vertices") {
    const synmov::Camera cam = test_camera();  // looks along +y from y = -3
    synmov::Scene scene;
    synmov::StaticGeometry statics;
    statics.materials.push_back({});
    synmov::Mesh front = quad_mesh({1, 3, 0.5}, 0.5), behind = quad_mesh({1, -8, 1}, 0.5),
                 side = quad_mesh({40, -2, 1}, 0.5);
    front.object_id = 1, behind.object_id = 2, side.object_id = 3;
    statics.meshes = {front, behind, side};
    const synmov::DrawList list = synmov::make_draw_list(scene, statics, {}, {}, cam);
    REQUIRE(list.batches.size() == 1);
    CHECK(list.batches[0].object_id == 1);
    CHECK(list.vertices.size() == 4);
    CHECK(list.indices.size() == 6);
    CHECK(list.width == 640);

    synmov::StaticGeometry bad = statics;
    bad.meshes[0].positions[2].x = NAN;
    CHECK_THROWS_AS(synmov::make_draw_list(scene, bad, {}, {}, cam), synmov::Error);
    bad = statics;
    bad.meshes[1].normals[0].z = INFINITY;  // even in a culled mesh
    CHECK_THROWS_AS(synmov::make_draw_list(scene, bad, {}, {}, cam), synmov::Error);
  }

  TEST_CASE("a PNG that ends early is refused with the chunk and byte, a whole one is read") {
    // A folder of its own: the round-trip case below counts the files of scratch_dir().
    const fs::path dir = scratch_dir() / "png_cut";
    fs::create_directories(dir);
    synmov::Image<std::uint8_t> img(40, 30, 1);
    synmov::RandomStream rs(3, 1, 4);
    for (auto& p : img.pixels) p = std::uint8_t(rs.next_u64() >> 56);
    synmov::write_png(dir / "whole.png", img);
    std::ifstream in(dir / "whole.png", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    CHECK_NOTHROW(synmov::check_png_complete(dir / "whole.png"));
    CHECK(synmov::read_image8(dir / "whole.png").pixels == img.pixels);
    // Every cut: inside the signature (not a PNG: the decoder's refusal), in a chunk, before IEND.
    for (const std::size_t cut : {std::size_t(4), std::size_t(8), std::size_t(20), std::size_t(40),
                                  bytes.size() / 2, bytes.size() - 1}) {
      CAPTURE(cut);
      {
        std::ofstream out(dir / "cut.png", std::ios::binary | std::ios::trunc);
        out.write(bytes.data(), std::streamsize(cut));
      }
      try {
        (void)synmov::read_image8(dir / "cut.png");
        FAIL("a PNG cut at byte " << cut << " was read");
      } catch (const synmov::Error& e) {
        const std::string m = e.what();
        CHECK(m.rfind((dir / "cut.png").string() + ": cannot", 0) == 0);
        if (cut >= 8) CHECK(m.find("truncated PNG") != std::string::npos);
      }
    }
    fs::remove_all(dir);
  }

  TEST_CASE("images round-trip through PNG, 16-bit PNG and EXR") {
    const fs::path dir = scratch_dir();
    synmov::Image<std::uint8_t> rgb(7, 5, 3);
    synmov::Image<std::uint16_t> ids(7, 5, 1);
    synmov::Image<float> depth(7, 5, 1);
    synmov::RandomStream rs(9, 9, 9);
    for (auto& p : rgb.pixels) p = std::uint8_t(rs.next_u64() >> 56);
    for (auto& p : ids.pixels) p = std::uint16_t(rs.next_u64() >> 48);
    for (auto& p : depth.pixels) p = float(rs.uniform(0.1, 30.0));
    depth.pixels[3] = INFINITY;
    synmov::write_png(dir / "rgb.png", rgb);
    synmov::write_png16(dir / "ids.png", ids);
    synmov::write_exr(dir / "depth.exr", depth);
    const auto rgb2 = synmov::read_image8(dir / "rgb.png");
    const auto ids2 = synmov::read_image16(dir / "ids.png");
    const auto depth2 = synmov::read_imagef(dir / "depth.exr");
    CHECK(rgb2.width == 7);
    CHECK(rgb2.channels == 3);
    CHECK(rgb2.pixels == rgb.pixels);
    CHECK(ids2.pixels == ids.pixels);
    CHECK(depth2.pixels == depth.pixels);
    // Only the three files exist: no temporaries left behind.
    int files = 0;
    for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
    CHECK(files == 3);
    fs::remove_all(dir);
  }

  TEST_CASE("frame-like PNGs read back exactly and the same image gives the same bytes") {
    // Images like the frames the writers' settings were chosen on (image_io.cpp: fixed row
    // filters, fast zlib, run-length strategy for 16-bit): smooth shading with noise, flat
    // regions with hard edges, and ids above 255 (both bytes of a 16-bit sample in use).
    const fs::path dir = scratch_dir() / "png_frames";
    fs::create_directories(dir);
    synmov::RandomStream rs(5, 2, 7);
    synmov::Image<std::uint8_t> rgb(160, 120, 3), labels(160, 120, 1);
    synmov::Image<std::uint16_t> ids(160, 120, 1);
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 160; ++x) {
        for (int k = 0; k < 3; ++k)
          rgb.at(x, y, k) = std::uint8_t((x + 2 * y + 40 * k + int(rs.next_u64() >> 61)) & 0xff);
        const bool person = (x - 60) * (x - 60) + (y - 50) * (y - 50) < 400;
        ids.at(x, y) = person ? 1234 : (x > 120 ? 65535 : 0);
        labels.at(x, y) = person ? 255 : (y > 100 ? 50 : 0);
      }
    const auto bytes = [](const fs::path& p) {
      std::ifstream in(p, std::ios::binary);
      return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    };
    synmov::write_png(dir / "rgb.png", rgb);
    synmov::write_png(dir / "labels.png", labels);
    synmov::write_png16(dir / "ids.png", ids);
    CHECK(synmov::read_image8(dir / "rgb.png").pixels == rgb.pixels);
    CHECK(synmov::read_image8(dir / "labels.png").pixels == labels.pixels);
    CHECK(synmov::read_image16(dir / "ids.png").pixels == ids.pixels);
    const std::string first = bytes(dir / "rgb.png"), first_ids = bytes(dir / "ids.png");
    synmov::write_png(dir / "rgb.png", rgb);
    synmov::write_png16(dir / "ids.png", ids);
    CHECK(bytes(dir / "rgb.png") == first);
    CHECK(bytes(dir / "ids.png") == first_ids);
    fs::remove_all(dir);
  }

  TEST_CASE("writing into a missing folder throws and leaves no file") {
    const fs::path dir = scratch_dir();
    const fs::path target = dir / "missing" / "out.png";
    synmov::Image<std::uint8_t> img(4, 4, 3, 128);
    CHECK_THROWS_AS(synmov::write_png(target, img), synmov::Error);
    CHECK_THROWS_AS(synmov::write_file_atomic(dir / "missing" / "x.txt", "hello"), synmov::Error);
    CHECK(!fs::exists(dir / "missing"));
    CHECK(fs::is_empty(dir));
    fs::remove_all(dir);
  }
}

TEST_SUITE("lib") {
  TEST_CASE("srgb8 thresholds are the exact steps of linear_to_srgb8") {
    const auto& t = synmov::srgb8_thresholds();
    CHECK(std::isinf(t[0]));
    for (int k = 1; k < 256; ++k) {
      INFO("k = ", k);
      CHECK(synmov::linear_to_srgb8(t[k]) >= k);
      CHECK(synmov::linear_to_srgb8(std::nextafter(t[k], 0.0f)) < k);
      if (k > 1) CHECK(t[k] > t[k - 1]);
    }
    for (int b = 0; b < 256; ++b)
      CHECK(synmov::linear_to_srgb8(synmov::srgb8_to_linear(std::uint8_t(b))) == b);
  }
}

TEST_SUITE("lib") {
  TEST_CASE("channel lists: names combine, all is every channel, an unknown name is refused") {
    using namespace synmov;
    CHECK(parse_channels("rgb,depth") == (kChannelRgb | kChannelDepth));
    CHECK(parse_channels("all") == (kChannelRgb | kChannelDepth | kChannelInstance |
                                    kChannelObject | kChannelShadow | kChannelLabels));
    CHECK(parse_channels("labels,all") == kAllChannels);
    CHECK_THROWS_WITH_AS(parse_channels("rgb,mask"), doctest::Contains("unknown channel 'mask'"),
                         Error);
  }
}
