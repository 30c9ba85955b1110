// The static light bake (light/): what reaches each texel, the bounce, determinism, the cache
// and the light factors of moving meshes.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "synmov/light.h"
#include "test_plans.h"

using namespace synmov;
using synmov::fields::test::pedestal;
using synmov::fields::test::room;

namespace {

PointLight lamp(glm::dvec3 at, double radius = 16.0) {
  PointLight l;
  l.id = "lamp";
  l.position = at;
  l.intensity = glm::vec3(2.0f);
  l.constant = 1.0f;
  l.linear = 0.1f;
  l.quadratic = 0.05f;
  l.radius = radius;
  return l;
}

// Two 6 x 5 m rooms side by side with no door between them (x = 6 is a solid wall): a lamp in
// the west one ("lit"), a pedestal (0.6 x 0.6 x 1 m) at (2, 2.5) west of the lamp.
Scene two_rooms() {
  Scene s;
  s.name = "sealed";
  s.plan.wall_height = 3.0;
  s.plan.rooms.push_back(room("lit", {{0, 0}, {6, 0}, {6, 5}, {0, 5}}));
  s.plan.rooms.push_back(room("sealed", {{6, 0}, {12, 0}, {12, 5}, {6, 5}}));
  Exhibit e = pedestal("block", "lit", {2.0, 2.5});
  e.height = 1.0;
  s.exhibits.push_back(e);
  s.lights.push_back(lamp({3.0, 2.5, 2.5}));
  return s;
}

// The two rooms of the light-leak report: no door between them (x = 6 is a solid wall 0.2 m
// thick), a door out of the west room ("lit"), a lamp in it 0.4 m from the shared wall and
// 0.2 m under the ceiling, no ambient, no exhibits.
Scene sealed_pair() {
  Scene s;
  s.name = "sealed";
  s.ambient = glm::vec3(0.0f);
  s.plan.wall_height = 3.0;
  s.plan.wall_thickness = 0.2;
  s.plan.rooms.push_back(room("lit", {{0, 0}, {6, 0}, {6, 5}, {0, 5}}));
  s.plan.rooms.push_back(room("sealed", {{6, 0}, {12, 0}, {12, 5}, {6, 5}}));
  Door d;
  d.id = "out";
  d.at = {3.0, 0.0};
  d.width = 1.2;
  d.height = 2.2;
  s.plan.doors.push_back(d);
  PointLight l = lamp({5.5, 2.5, 2.8}, 30.0);
  l.intensity = glm::vec3(3.0f);
  l.quadratic = 0.02f;
  s.lights.push_back(l);
  return s;
}

// One 12 x 5 m room, a lamp of radius 4 m near its west end.
Scene long_room() {
  Scene s;
  s.name = "long";
  s.plan.wall_height = 3.0;
  s.plan.rooms.push_back(room("hall", {{0, 0}, {12, 0}, {12, 5}, {0, 5}}));
  s.lights.push_back(lamp({1.5, 2.5, 2.5}, 4.0));
  return s;
}

const Mesh& mesh_named(const StaticGeometry& g, const std::string& name) {
  for (const Mesh& m : g.meshes)
    if (m.name == name) return m;
  FAIL("no mesh " << name);
  return g.meshes.front();
}

// The floor texel under (x, y): a ray down from 0.5 m finds the floor triangle.
struct TexelRef {
  int chart = -1;
  std::size_t index = 0;
};
TexelRef floor_texel(const LightBakeScene& L, double x, double y) {
  const auto h = L.rays().intersect({x, y, 0.5}, {0, 0, -1}, 10.0);
  REQUIRE(h.has_value());
  const Mesh& m = L.geometry().meshes[std::size_t(L.triangle_mesh(h->triangle))];
  REQUIRE(m.chart >= 0);
  const glm::vec2 lm = L.lightmap_at(h->triangle, {x, y, 0.0});
  const LightmapChart& c = L.geometry().charts[std::size_t(m.chart)];
  const int i = int(std::floor(lm.x)), j = int(std::floor(lm.y));
  REQUIRE(i >= 0);
  REQUIRE(j >= 0);
  REQUIRE(i < c.width);
  REQUIRE(j < c.height);
  return {m.chart, std::size_t(j) * std::size_t(c.width) + std::size_t(i)};
}

bool all_vertices_in(const Mesh& m, double x0, double x1) {
  for (const glm::vec3& p : m.positions)
    if (!(p.x >= x0 && p.x <= x1)) return false;
  return true;
}

bool same_charts(const StaticGeometry& a, const StaticGeometry& b) {
  if (a.charts.size() != b.charts.size() || a.meshes.size() != b.meshes.size()) return false;
  for (std::size_t c = 0; c < a.charts.size(); ++c) {
    const LightmapChart &x = a.charts[c], &y = b.charts[c];
    if (x.width != y.width || x.height != y.height || x.any_visible != y.any_visible) return false;
    if (std::memcmp(x.visible.data(), y.visible.data(), x.visible.size() * 2) != 0) return false;
    if (std::memcmp(x.indirect.data(), y.indirect.data(), x.indirect.size() * 12) != 0)
      return false;
  }
  for (std::size_t m = 0; m < a.meshes.size(); ++m)
    if (a.meshes[m].lightmap != b.meshes[m].lightmap || a.meshes[m].indices != b.meshes[m].indices)
      return false;
  return true;
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::path(SYNMOV_BINARY_DIR) / "light_test_cache" / name;
  std::filesystem::remove_all(d);
  return d;
}

}  // namespace

TEST_SUITE("light") {
  TEST_CASE("charts: planar groups with texel-unit lightmap coordinates and a half-texel margin") {
    const Scene s = two_rooms();
    const StaticGeometry statics = build_static_geometry(s);
    BakeOptions o;
    o.bounce_rays = 0;
    const StaticGeometry g = bake_static_light(s, statics, o);
    CHECK(g.texel_size == 0.25);
    CHECK(g.charts.size() == g.meshes.size());
    CHECK(g.meshes.size() >= statics.meshes.size());
    for (std::size_t k = 0; k < g.meshes.size(); ++k) {
      const Mesh& m = g.meshes[k];
      CHECK(m.chart == int(k));
      REQUIRE(m.lightmap.size() == m.positions.size());
      const LightmapChart& c = g.charts[k];
      for (const glm::vec2& lm : m.lightmap) {
        CHECK(lm.x >= 0.5f - 1e-4f);
        CHECK(lm.y >= 0.5f - 1e-4f);
        CHECK(lm.x <= float(c.width) - 0.5f + 1e-4f);
        CHECK(lm.y <= float(c.height) - 0.5f + 1e-4f);
      }
    }
    // The 6 x 5 m floor is one chart of 25 x 21 texels (bounds / 0.25 m + 1).
    const Mesh& floor = mesh_named(g, "room/lit/floor");
    CHECK(g.charts[std::size_t(floor.chart)].width == 25);
    CHECK(g.charts[std::size_t(floor.chart)].height == 21);
    // A pedestal (a box) is six charts, one per face.
    int faces = 0;
    for (const Mesh& m : g.meshes) faces += m.name == "exhibit/block";
    CHECK(faces >= 5);
    BakeOptions bad;
    bad.texel_size = 0;
    CHECK_THROWS_WITH_AS(bake_static_light(s, statics, bad), doctest::Contains("texel_size"),
                         Error);
    bad = {};
    bad.texel_size = 1e-3;  // 6 m / 1 mm > kMaxImageSide texels
    CHECK_THROWS_WITH_AS(bake_static_light(s, statics, bad), doctest::Contains("larger texel size"),
                         Error);
  }

  TEST_CASE("a sealed room next to a lit one stays dark: no visible bit, no indirect") {
    const Scene s = two_rooms();
    const StaticGeometry g = bake_static_light(s, build_static_geometry(s), {});
    int sealed = 0, lit_visible = 0;
    for (const Mesh& m : g.meshes) {
      const LightmapChart& c = g.charts[std::size_t(m.chart)];
      if (all_vertices_in(m, 6.1 - 1e-4, 12.1 + 1e-4)) {
        ++sealed;
        for (std::size_t k = 0; k < c.visible.size(); ++k) {
          CHECK(c.visible[k] == 0);
          CHECK(c.indirect[k] == glm::vec3(0.0f));
        }
        CHECK(c.any_visible == 0);
      }
      if (m.name == "room/lit/floor") lit_visible = c.any_visible;
    }
    CHECK(sealed >= 5);  // floor, ceiling, inner wall faces
    CHECK(lit_visible == 1);
  }

  TEST_CASE("sealed room: no texel of its floor, ceiling or inner wall faces is lit") {
    // Floors and ceilings run to the walls' centre lines and the inner faces of the south and
    // north walls run into the shared wall, so the first texel column of those charts lies
    // inside the shared wall; bounce rays from there used to reach the hidden ends of the lit
    // room's wall faces in the junction and carry their lit texels into the sealed room.
    const Scene s = sealed_pair();
    const StaticGeometry statics = build_static_geometry(s);
    // The sealed room's open interior: x in [6.1, 11.9], y in [0.1, 4.9], z in [0, 3]. A chart
    // bounds it when all its vertices lie on one face plane of that box, its winding normal
    // points into the box and its extent overlaps the face with positive area. Returns the
    // face (-x, +x, -y, +y, -z, +z sides of the box: 0..5) or -1.
    const glm::dvec3 lo(6.1, 0.1, 0.0), hi(11.9, 4.9, 3.0);
    auto sealed_room_face = [&](const Mesh& m) {
      if (m.indices.size() < 3) return -1;
      const glm::dvec3 a(m.positions[m.indices[0]]), b(m.positions[m.indices[1]]),
          c(m.positions[m.indices[2]]);
      const glm::dvec3 n = glm::normalize(glm::cross(b - a, c - a));
      for (int axis = 0; axis < 3; ++axis) {
        if (std::abs(std::abs(n[axis]) - 1.0) > 1e-6) continue;
        const double plane = n[axis] > 0 ? lo[axis] : hi[axis];
        glm::dvec3 mlo(1e30), mhi(-1e30);
        for (const glm::vec3& p : m.positions) {
          if (std::abs(double(p[axis]) - plane) > 1e-4) return -1;
          mlo = glm::min(mlo, glm::dvec3(p));
          mhi = glm::max(mhi, glm::dvec3(p));
        }
        for (int o = 0; o < 3; ++o)
          if (o != axis && !(std::min(mhi[o], hi[o]) - std::max(mlo[o], lo[o]) > 1e-3)) return -1;
        return 2 * axis + (n[axis] > 0 ? 0 : 1);
      }
      return -1;
    };
    for (int threads : {1, 2}) {
      CAPTURE(threads);
      BakeOptions o;
      o.threads = threads;
      const StaticGeometry g = bake_static_light(s, statics, o);
      int faces[6] = {0, 0, 0, 0, 0, 0};  // -x, +x, -y, +y, -z, +z sides of the box
      bool lit_floor = false, lit_bounce = false;
      for (const Mesh& m : g.meshes) {
        const LightmapChart& c = g.charts[std::size_t(m.chart)];
        if (m.name == "room/lit/floor") {
          lit_floor = c.any_visible == 1;
          for (const glm::vec3& e : c.indirect) lit_bounce = lit_bounce || e.x > 0;
        }
        const int side = sealed_room_face(m);
        if (side < 0) continue;
        CAPTURE(m.name);
        CAPTURE(m.chart);
        ++faces[side];
        int lit = 0, bounced = 0;
        for (std::size_t k = 0; k < c.visible.size(); ++k) {
          lit += c.visible[k] != 0;
          bounced += c.indirect[k] != glm::vec3(0.0f);
        }
        CHECK(lit == 0);
        CHECK(bounced == 0);
        CHECK(c.any_visible == 0);
      }
      for (int f = 0; f < 6; ++f) CHECK(faces[f] >= 1);  // floor, ceiling and four walls found
      CHECK(lit_floor);
      CHECK(lit_bounce);
    }
  }

  TEST_CASE("a pedestal casts a static shadow on the floor") {
    const Scene s = two_rooms();
    const LightBakeScene L(s, bake_static_light(s, build_static_geometry(s), {}));
    auto bit = [&](double x, double y) {
      const TexelRef t = floor_texel(L, x, y);
      return L.geometry().charts[std::size_t(t.chart)].visible[t.index] & 1u;
    };
    // Lamp (3, 2.5, 2.5), pedestal x in [1.7, 2.3], y in [2.2, 2.8], 1 m tall: its shadow on
    // the floor runs from x = 0.83 to the pedestal along y = 2.5.
    CHECK(bit(1.2, 2.5) == 0);
    CHECK(bit(1.0, 2.5) == 0);
    CHECK(bit(1.2, 4.0) == 1);  // beside it
    CHECK(bit(1.2, 1.0) == 1);
    CHECK(bit(0.5, 2.5) == 1);  // beyond the shadow's end
    CHECK(bit(4.0, 2.5) == 1);  // on the lamp's side
  }

  TEST_CASE("texels beyond the light's radius are clear") {
    const Scene s = long_room();
    const LightBakeScene L(s, bake_static_light(s, build_static_geometry(s), {}));
    const glm::dvec3 lp = s.lights[0].position;
    int near = 0, far = 0;
    for (double x = 0.3; x < 11.8; x += 0.25)
      for (double y = 0.3; y < 4.8; y += 0.25) {
        const TexelRef t = floor_texel(L, x, y);
        const bool b = L.geometry().charts[std::size_t(t.chart)].visible[t.index] & 1u;
        const double d = std::sqrt((x - lp.x) * (x - lp.x) + (y - lp.y) * (y - lp.y) + lp.z * lp.z);
        if (d > 4.0 + 0.25) {
          CHECK_FALSE(b);
          ++far;
        }
        if (d < 4.0 - 0.25) {
          CHECK(b);
          ++near;
        }
      }
    CHECK(far > 100);
    CHECK(near > 20);
  }

  TEST_CASE("the bake is identical with 1 and 2 threads") {
    const Scene s = two_rooms();
    const StaticGeometry statics = build_static_geometry(s);
    BakeOptions o;
    o.bounce_rays = 16;
    const StaticGeometry a = bake_static_light(s, statics, o);
    o.threads = 2;
    const StaticGeometry b = bake_static_light(s, statics, o);
    CHECK(same_charts(a, b));
  }

  TEST_CASE("cache: the second call loads, a corrupt or truncated file is rebaked") {
    const Scene s = two_rooms();
    const StaticGeometry statics = build_static_geometry(s);
    BakeOptions o;
    o.bounce_rays = 8;
    const auto dir = fresh_dir("basic");
    const CachedBake first = bake_static_light_cached(s, statics, o, dir.string());
    CHECK_FALSE(first.loaded);
    CHECK(first.note == "no cache file");
    REQUIRE(std::filesystem::exists(first.file));
    const CachedBake second = bake_static_light_cached(s, statics, o, dir.string());
    CHECK(second.loaded);
    CHECK(second.note.empty());
    CHECK(same_charts(first.geometry, second.geometry));
    CHECK(second.geometry.texel_size == o.texel_size);
    // The thread count is not part of the key.
    o.threads = 2;
    CHECK(bake_static_light_cached(s, statics, o, dir.string()).loaded);
    // The options are: another texel size is another file.
    BakeOptions other = o;
    other.texel_size = 0.5;
    CHECK(bake_cache_key(s, statics, other) != first.key);
    Scene moved = s;
    moved.lights[0].radius = 10;
    CHECK(bake_cache_key(moved, statics, o) != first.key);

    // One flipped byte in the middle of the texels.
    {
      std::fstream f(first.file, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(200);
      char c = 0;
      f.read(&c, 1);
      f.seekp(200);
      c = char(c ^ 0x5a);
      f.write(&c, 1);
    }
    const CachedBake third = bake_static_light_cached(s, statics, o, dir.string());
    CHECK_FALSE(third.loaded);
    CHECK(third.note.find("checksum") != std::string::npos);
    CHECK(same_charts(first.geometry, third.geometry));
    CHECK(bake_static_light_cached(s, statics, o, dir.string()).loaded);  // rewritten
    // Truncated.
    std::filesystem::resize_file(first.file, std::filesystem::file_size(first.file) / 2);
    const CachedBake fourth = bake_static_light_cached(s, statics, o, dir.string());
    CHECK_FALSE(fourth.loaded);
    CHECK_FALSE(fourth.note.empty());
    CHECK(same_charts(first.geometry, fourth.geometry));
    std::filesystem::resize_file(first.file, 10);
    CHECK(bake_static_light_cached(s, statics, o, dir.string()).note == "cache file truncated");
    // No cache directory: bake only.
    const CachedBake none = bake_static_light_cached(s, statics, o, "");
    CHECK_FALSE(none.loaded);
    CHECK(none.file.empty());
  }

  TEST_CASE("indirect agrees with a brute-force one-bounce reference") {
    // One closed 6 x 5 m room, lamp in the middle: compare texels away from the walls with
    // 4096 independent rays at the texel's exact point with exact visibility at each hit.
    Scene s;
    s.plan.wall_height = 3.0;
    s.plan.rooms.push_back(room("box", {{0, 0}, {6, 0}, {6, 5}, {0, 5}}));
    s.plan.rooms[0].floor_albedo = glm::vec3(0.6f);
    s.plan.rooms[0].wall_albedo = glm::vec3(0.8f);
    s.plan.rooms[0].ceiling_albedo = glm::vec3(0.9f);
    s.lights.push_back(lamp({3.0, 2.5, 2.5}));
    BakeOptions o;
    o.bounce_rays = 256;
    const LightBakeScene L(s, bake_static_light(s, build_static_geometry(s), o));
    double sum_rel = 0, max_rel = 0;
    int n = 0;
    for (double x = 0.75; x < 5.5; x += 1.0)
      for (double y = 0.75; y < 4.5; y += 1.0) {
        // A texel centre: the bilinear value there is the texel's own.
        const TexelRef t = floor_texel(L, x, y);
        const LightmapChart& c = L.geometry().charts[std::size_t(t.chart)];
        const glm::vec3 baked = c.indirect[t.index];
        const glm::dvec3 ref = L.indirect_reference({x, y, 0.0}, {0, 0, 1}, 4096, 7);
        REQUIRE(ref.x > 0);
        const double rel = std::abs(double(baked.x) - ref.x) / ref.x;
        sum_rel += rel;
        max_rel = std::max(max_rel, rel);
        ++n;
      }
    MESSAGE("indirect vs reference: mean relative error " << sum_rel / n << ", max " << max_rel
                                                          << " over " << n << " texels");
    CHECK(sum_rel / n < 0.05);
    CHECK(max_rel < 0.12);
  }

  TEST_CASE("dynamic light factor: 0 in a sealed room, 1 in the open") {
    const Scene s = two_rooms();
    const LightBakeScene L(s, bake_static_light(s, build_static_geometry(s), {}));
    auto person = [](double x, double y) {
      Mesh m;
      m.name = "person";
      m.instance_id = 1;
      for (int k = 0; k < 20; ++k)
        m.positions.push_back(
            glm::vec3(float(x + 0.2 * std::cos(k)), float(y + 0.2 * std::sin(k)), float(0.1 * k)));
      return m;
    };
    Mesh dark = person(9.0, 2.5), open = person(4.5, 1.0);
    light_dynamic_mesh(L, dark);
    light_dynamic_mesh(L, open);
    CHECK(dark.light_factor[0] == 0.0f);
    CHECK(dark.indirect == glm::vec3(0.0f));
    CHECK(open.light_factor[0] == 1.0f);
    CHECK(open.indirect.x > 0.0f);
    for (int l = 1; l < kMaxBakedLights; ++l) CHECK(open.light_factor[std::size_t(l)] == 1.0f);
    // Half hidden behind the pedestal: some samples in its shadow (below 1 m at x < 1.7).
    Mesh half = person(1.2, 2.5);
    light_dynamic_mesh(L, half);
    CHECK(half.light_factor[0] > 0.0f);
    CHECK(half.light_factor[0] < 1.0f);
  }
}
