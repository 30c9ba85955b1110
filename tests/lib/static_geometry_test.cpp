// build_static_geometry: closed walls with open doors, exact floors, outward normals, no
// coincident surfaces, deterministic ids and textures.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <set>

#include "synmov/lib.h"

using glm::dvec2;
using glm::dvec3;

namespace {

struct Tri {
  dvec3 a, b, c, n;  // n: the mesh's vertex normal (flat faces)
  std::uint16_t object;
  std::string mesh;
};

std::vector<Tri> triangles(const synmov::StaticGeometry& g) {
  std::vector<Tri> out;
  for (const auto& m : g.meshes)
    for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3)
      out.push_back({dvec3(m.positions[m.indices[i]]), dvec3(m.positions[m.indices[i + 1]]),
                     dvec3(m.positions[m.indices[i + 2]]), dvec3(m.normals[m.indices[i]]),
                     m.object_id, m.name});
  return out;
}

bool starts_with(const std::string& s, const char* p) {
  return s.rfind(p, 0) == 0;
}

// Nearest hit of the ray o + s d (s > 0) with a triangle, Moller-Trumbore in double.
bool ray_hit(const dvec3& o, const dvec3& d, const Tri& t, double& s) {
  const dvec3 e1 = t.b - t.a, e2 = t.c - t.a, p = glm::cross(d, e2);
  const double det = glm::dot(e1, p);
  if (std::fabs(det) < 1e-14) return false;
  const dvec3 q = o - t.a;
  const double u = glm::dot(q, p) / det;
  if (u < -1e-12 || u > 1 + 1e-12) return false;
  const dvec3 r = glm::cross(q, e1);
  const double v = glm::dot(d, r) / det;
  if (v < -1e-12 || u + v > 1 + 1e-12) return false;
  s = glm::dot(e2, r) / det;
  return s > 0;
}

// True when p lies inside the closed solids made of `tris`: the nearest surface straight
// above p is one the ray leaves through (normal pointing up).
bool inside(const dvec3& p, const std::vector<const Tri*>& tris) {
  double best = INFINITY;
  double nz = 0;
  for (const Tri* t : tris) {
    double s;
    if (ray_hit(p, {0, 0, 1}, *t, s) && s < best) best = s, nz = t->n.z;
  }
  return std::isfinite(best) && nz > 0;
}

std::vector<const Tri*> walls_of(const std::vector<Tri>& all) {
  std::vector<const Tri*> w;
  for (const Tri& t : all)
    if (starts_with(t.mesh, "wall/")) w.push_back(&t);
  return w;
}

synmov::Scene scene(const char* json) {
  return synmov::parse_scene(json, "geometry_test.json");
}

// Test plans: the museum plus plans with T-junctions, an acute corner, a Y junction (pillar)
// and doors in shared and outside walls.
std::vector<synmov::Scene> plans() {
  std::vector<synmov::Scene> s;
  s.push_back(synmov::builtin_museum());
  s.push_back(scene(R"({"floor_plan": {"wall_height": 3, "wall_thickness": 0.2,
    "rooms": [{"id": "a", "polygon": [[0, 0], [5, 0], [5, 4], [0, 4]]},
              {"id": "b", "polygon": [[5, -1], [9, -1], [9, 4], [5, 4]]},
              {"id": "c", "polygon": [[0, 4], [9, 4], [9, 7], [0, 7]]}],
    "doors": [{"id": "d", "at": [5, 2], "width": 1, "height": 2.2},
              {"id": "e", "at": [7, 4], "width": 1.2, "height": 3},
              {"id": "front", "at": [2.5, 0], "width": 1.2}]}})"));
  s.push_back(scene(R"({"floor_plan": {"wall_height": 2.5, "wall_thickness": 0.3,
    "rooms": [{"id": "tri", "polygon": [[0, 0], [8, 0], [2, 3]]},
              {"id": "l", "polygon": [[0, -6], [8, -6], [8, 0], [0, 0]]}],
    "doors": [{"id": "d", "at": [4, 0], "width": 1.0, "height": 2}]}})"));
  s.push_back(scene(R"({"floor_plan": {"wall_thickness": 0.2,
    "rooms": [{"id": "a", "polygon": [[0, 0], [3.4641016151377544, -2], [3.4641016151377544, 2], [0, 4]]},
              {"id": "b", "polygon": [[0, 0], [0, 4], [-3.4641016151377544, 2], [-3.4641016151377544, -2]]},
              {"id": "c", "polygon": [[0, 0], [-3.4641016151377544, -2], [0, -4], [3.4641016151377544, -2]]}],
    "doors": [{"id": "ab", "at": [0, 2.5], "width": 1.2}]}})"));
  // Four rooms in a 2 x 2 grid: an X junction in the middle.
  s.push_back(scene(R"({"floor_plan": {"wall_thickness": 0.25,
    "rooms": [{"id": "a", "polygon": [[0, 0], [4, 0], [4, 3], [0, 3]]},
              {"id": "b", "polygon": [[4, 0], [9, 0], [9, 3], [4, 3]]},
              {"id": "c", "polygon": [[0, 3], [4, 3], [4, 7], [0, 7]]},
              {"id": "d", "polygon": [[4, 3], [9, 3], [9, 7], [4, 7]]}],
    "doors": [{"id": "ab", "at": [4, 1.5], "width": 1}, {"id": "cd", "at": [6, 3], "width": 1}]}})"));
  return s;
}

}  // namespace

TEST_SUITE("lib") {
  TEST_CASE("walls cover every room edge except door openings") {
    for (const synmov::Scene& s : plans()) {
      CAPTURE(s.source);
      const auto g = synmov::build_static_geometry(s);
      const auto all = triangles(g);
      const auto walls = walls_of(all);
      const double t = s.plan.wall_thickness, H = s.plan.wall_height;
      for (const auto& room : s.plan.rooms)
        for (std::size_t i = 0; i < room.polygon.size(); ++i) {
          const dvec2 a = room.polygon[i], b = room.polygon[(i + 1) % room.polygon.size()];
          const double L = glm::length(b - a);
          const dvec2 u = (b - a) / L, n(-u.y, u.x);
          for (double sl = 0; sl <= L + 1e-9; sl += 0.05) {
            const double s_ = std::min(sl, L);
            const dvec2 p = a + u * s_;
            // Is this sample inside a door opening on this edge?
            bool in_door = false;
            double door_h = 0;
            for (const auto& d : s.plan.doors)
              if (synmov::geo::point_segment_distance(d.at, a, b) < 1e-3 &&
                  std::fabs(synmov::geo::along(d.at, a, b) - s_) < 0.5 * d.width - 1e-3)
                in_door = true, door_h = d.height;
            bool near_jamb = false;
            for (const auto& d : s.plan.doors)
              if (synmov::geo::point_segment_distance(d.at, a, b) < 1e-3 &&
                  std::fabs(std::fabs(synmov::geo::along(d.at, a, b) - s_) - 0.5 * d.width) <= 1e-3)
                near_jamb = true;
            if (near_jamb) continue;
            for (double across : {-0.45 * t, 0.0, 0.45 * t}) {
              const dvec2 q = p + n * across;
              CAPTURE(q.x);
              CAPTURE(q.y);
              if (!in_door) {
                CHECK(inside({q, 0.5 * H}, walls));
                CHECK(inside({q, 0.01}, walls));
              } else {
                CHECK(!inside({q, 0.01}, walls));  // open at floor level
                CHECK(!inside({q, 0.5 * door_h}, walls));
                if (door_h < H - 0.02) CHECK(inside({q, 0.5 * (door_h + H)}, walls));  // lintel
              }
            }
          }
        }
    }
  }

  TEST_CASE("wall corners and junctions leave no gap") {
    for (const synmov::Scene& s : plans()) {
      CAPTURE(s.source);
      const auto g = synmov::build_static_geometry(s);
      const auto all = triangles(g);
      const auto walls = walls_of(all);
      const double t = s.plan.wall_thickness;
      for (const auto& room : s.plan.rooms)
        for (const dvec2& v : room.polygon)
          for (int k = 0; k < 16; ++k) {
            const double a = 2 * std::numbers::pi * (k + 0.5) / 16;
            const dvec2 q = v + 0.45 * t * dvec2(std::cos(a), std::sin(a));
            CAPTURE(q.x);
            CAPTURE(q.y);
            CHECK(inside({q, 0.5 * s.plan.wall_height}, walls));
          }
    }
  }

  TEST_CASE("door openings are open through the whole wall thickness") {
    for (const synmov::Scene& s : plans()) {
      const auto g = synmov::build_static_geometry(s);
      const auto all = triangles(g);
      for (const auto& d : s.plan.doors) {
        // A horizontal ray across the wall through the opening, 5 cm above the floor, crosses
        // no wall triangle within the wall's thickness.
        dvec2 dir{0.0};
        for (const auto& room : s.plan.rooms)
          for (std::size_t i = 0; i < room.polygon.size(); ++i) {
            const dvec2 a = room.polygon[i], b = room.polygon[(i + 1) % room.polygon.size()];
            if (synmov::geo::point_segment_distance(d.at, a, b) < 1e-3)
              dir = glm::normalize(dvec2(-(b - a).y, (b - a).x));
          }
        REQUIRE(glm::length(dir) > 0.5);
        for (double off : {-0.4, 0.0, 0.4}) {
          const dvec2 along(-dir.y, dir.x);
          const dvec3 o(d.at + along * (off * d.width) - dir * s.plan.wall_thickness, 0.05);
          for (const Tri& t : all) {
            if (!starts_with(t.mesh, "wall/")) continue;
            double hit;
            if (ray_hit(o, dvec3(dir, 0.0), t, hit)) CHECK(hit > 2 * s.plan.wall_thickness);
          }
        }
      }
    }
  }

  TEST_CASE("floor triangles cover each room's area exactly") {
    for (const synmov::Scene& s : plans()) {
      const auto g = synmov::build_static_geometry(s);
      for (const auto& room : s.plan.rooms) {
        const double area = synmov::geo::signed_area(room.polygon);
        double sum = 0;
        for (const auto& t : synmov::triangulate(room.polygon))
          sum +=
              0.5 * synmov::geo::orient(room.polygon[t[0]], room.polygon[t[1]], room.polygon[t[2]]);
        CHECK(std::fabs(sum - area) <= 1e-9 * area);
        // The float mesh agrees to float precision, and lies at z = 0 facing up.
        for (const auto& m : g.meshes) {
          if (m.name != "room/" + room.id + "/floor") continue;
          double msum = 0;
          for (std::size_t i = 0; i < m.indices.size(); i += 3) {
            const dvec3 a(m.positions[m.indices[i]]), b(m.positions[m.indices[i + 1]]),
                c(m.positions[m.indices[i + 2]]);
            msum += 0.5 * glm::cross(b - a, c - a).z;
            CHECK(a.z == 0.0);
          }
          CHECK(std::fabs(msum - area) <= 1e-5 * area);
        }
      }
    }
  }

  TEST_CASE("triangles are non-degenerate, wound to match unit outward normals") {
    for (const synmov::Scene& s : plans()) {
      const auto g = synmov::build_static_geometry(s);
      const auto all = triangles(g);
      for (const auto& m : g.meshes)
        for (const auto& n : m.normals) CHECK(std::fabs(glm::length(dvec3(n)) - 1.0) < 1e-6);
      std::map<std::uint16_t, std::vector<const Tri*>> by_object;
      for (const Tri& t : all) by_object[t.object].push_back(&t);
      for (const Tri& t : all) {
        const dvec3 c = glm::cross(t.b - t.a, t.c - t.a);
        const double area2 = glm::length(c);
        CHECK(area2 > 1e-6);
        CHECK(glm::dot(c / area2, t.n) > 0.9999);
        // Outward: just behind the face is inside its object's solid, just in front outside.
        // Floors and ceilings are single surfaces, not solids.
        if (starts_with(t.mesh, "room/")) continue;
        const dvec3 centroid = (t.a + t.b + t.c) / 3.0;
        CAPTURE(t.mesh);
        CHECK(inside(centroid - 1e-3 * t.n, by_object[t.object]));
        CHECK(!inside(centroid + 1e-3 * t.n, by_object[t.object]));
      }
    }
  }

  TEST_CASE("no two objects share a surface (no duplicate walls, no z-fighting)") {
    for (const synmov::Scene& s : plans()) {
      CAPTURE(s.source);
      const auto g = synmov::build_static_geometry(s);
      const auto all = triangles(g);
      // Coplanar, same-facing triangles of different objects must not overlap with area.
      auto overlap = [](const Tri& p, const Tri& q) {
        const dvec3 n = p.n;
        const dvec3 u = glm::normalize(p.b - p.a), v = glm::cross(n, u);
        auto proj = [&](const dvec3& x) { return dvec2(glm::dot(x, u), glm::dot(x, v)); };
        const dvec2 P[3] = {proj(p.a), proj(p.b), proj(p.c)},
                    Q[3] = {proj(q.a), proj(q.b), proj(q.c)};
        for (const dvec2* T : {P, Q})
          for (int k = 0; k < 3; ++k) {
            const dvec2 e = T[(k + 1) % 3] - T[k], axis(-e.y, e.x);
            double p0 = INFINITY, p1 = -INFINITY, q0 = INFINITY, q1 = -INFINITY;
            for (int j = 0; j < 3; ++j) {
              p0 = std::min(p0, glm::dot(P[j], axis)), p1 = std::max(p1, glm::dot(P[j], axis));
              q0 = std::min(q0, glm::dot(Q[j], axis)), q1 = std::max(q1, glm::dot(Q[j], axis));
            }
            if (std::min(p1, q1) - std::max(p0, q0) <= 1e-6 * glm::length(axis)) return false;
          }
        return true;
      };
      int clashes = 0;
      for (std::size_t i = 0; i < all.size(); ++i)
        for (std::size_t j = i + 1; j < all.size(); ++j) {
          const Tri &p = all[i], &q = all[j];
          if (p.object == q.object) continue;
          // Wall, pillar and pedestal bottoms at z = 0 and wall and pillar tops at the ceiling
          // are hidden behind the floor and the ceiling (which face the other way) and behind
          // the wall solids themselves, so overlaps among them cannot be seen.
          auto hidden = [&](const Tri& x) {
            const double z = x.a.z;
            return std::fabs(x.n.z) == 1.0 && x.b.z == z && x.c.z == z &&
                   (z == 0.0 || z == float(s.plan.wall_height)) && !starts_with(x.mesh, "room/");
          };
          if (hidden(p) && hidden(q)) continue;
          if (glm::dot(p.n, q.n) < 1 - 1e-9) continue;
          if (std::fabs(glm::dot(q.a - p.a, p.n)) > 1e-5 ||
              std::fabs(glm::dot(q.b - p.a, p.n)) > 1e-5 ||
              std::fabs(glm::dot(q.c - p.a, p.n)) > 1e-5)
            continue;
          if (overlap(p, q)) {
            ++clashes;
            if (clashes < 5) MESSAGE(p.mesh << " and " << q.mesh << " share a surface");
          }
        }
      CHECK(clashes == 0);
    }
  }

  TEST_CASE("object ids are distinct, named and cover every mesh") {
    const synmov::Scene s = synmov::builtin_museum();
    const auto g = synmov::build_static_geometry(s);
    std::set<std::string> names;
    for (const auto& [id, name] : g.object_names) {
      CHECK(id >= 1);
      CHECK(names.insert(name).second);
    }
    for (const auto& r : s.plan.rooms) {
      CHECK(names.count("room/" + r.id + "/floor"));
      CHECK(names.count("room/" + r.id + "/ceiling"));
    }
    for (const auto& e : s.exhibits) CHECK(names.count("exhibit/" + e.id));
    for (const auto& m : g.meshes) {
      REQUIRE(g.object_names.count(m.object_id));
      CHECK(starts_with(m.name, g.object_names.at(m.object_id).c_str()));
      CHECK(m.instance_id == 0);
      CHECK(m.material >= 0);
      CHECK(std::size_t(m.material) < g.materials.size());
      CHECK(m.normals.size() == m.positions.size());
      CHECK((m.uvs.empty() || m.uvs.size() == m.positions.size()));
    }
    // Shared walls are one object each: far fewer wall objects than room edges.
    std::size_t edges = 0, wall_objects = 0;
    for (const auto& r : s.plan.rooms) edges += r.polygon.size();
    for (const auto& [id, name] : g.object_names) wall_objects += starts_with(name, "wall/");
    CHECK(wall_objects < edges);
  }

  TEST_CASE("pedestals and wall pieces are boxes of 12 triangles") {
    const synmov::Scene s = synmov::builtin_museum();
    const auto g = synmov::build_static_geometry(s);
    const auto layout = synmov::plan_layout(s);
    std::map<std::string, std::size_t> tris;
    for (const auto& m : g.meshes) tris[g.object_names.at(m.object_id)] += m.indices.size() / 3;
    for (const auto& e : s.exhibits) CHECK(tris["exhibit/" + e.id] == 12);
    // A plain piece is one box; each door adds a jamb box and a lintel box without end faces
    // (the jambs' faces continue above the opening): 12 + 20 per door.
    std::size_t with_doors = 0;
    for (std::size_t n = 0; n < layout.walls.size(); ++n) {
      const std::size_t doors = layout.walls[n].doors.size();
      with_doors += doors > 0;
      CHECK(tris["wall/" + std::to_string(n)] == 12 + 20 * doors);
    }
    CHECK(with_doors == s.plan.doors.size());
  }

  TEST_CASE("static geometry and painting textures are deterministic") {
    const synmov::Scene s = synmov::builtin_museum();
    const auto g1 = synmov::build_static_geometry(s);
    const auto g2 = synmov::build_static_geometry(s);
    REQUIRE(g1.meshes.size() == g2.meshes.size());
    for (std::size_t i = 0; i < g1.meshes.size(); ++i) {
      CHECK(g1.meshes[i].name == g2.meshes[i].name);
      REQUIRE(g1.meshes[i].positions.size() == g2.meshes[i].positions.size());
      CHECK(std::memcmp(g1.meshes[i].positions.data(), g2.meshes[i].positions.data(),
                        g1.meshes[i].positions.size() * sizeof(glm::vec3)) == 0);
      CHECK(g1.meshes[i].indices == g2.meshes[i].indices);
    }
    std::size_t paintings = 0;
    for (const auto& e : s.exhibits) paintings += e.kind == synmov::ExhibitKind::Painting;
    REQUIRE(g1.textures.size() == paintings);
    std::set<std::string> hashes;
    for (std::size_t i = 0; i < g1.textures.size(); ++i) {
      CHECK(g1.textures[i].width == 64);
      CHECK(g1.textures[i].height == 48);
      CHECK(g1.textures[i].channels == 3);
      CHECK(synmov::sha256_hex(g1.textures[i]) == synmov::sha256_hex(g2.textures[i]));
      hashes.insert(synmov::sha256_hex(g1.textures[i]));
    }
    CHECK(hashes.size() == g1.textures.size());  // every painting looks different
    synmov::Scene other = s;
    other.seed += 1;
    const auto g3 = synmov::build_static_geometry(other);
    CHECK(synmov::sha256_hex(g3.textures[0]) != synmov::sha256_hex(g1.textures[0]));
    // Canvases reference their texture and carry uvs in [0, 1].
    int canvases = 0;
    for (const auto& m : g1.meshes)
      if (g1.materials[m.material].texture >= 0) {
        ++canvases;
        REQUIRE(m.uvs.size() == m.positions.size());
        for (const auto& uv : m.uvs) {
          CHECK(uv.x >= 0);
          CHECK(uv.x <= 1);
          CHECK(uv.y >= 0);
          CHECK(uv.y <= 1);
        }
      }
    CHECK(canvases == int(paintings));
  }

  TEST_CASE("paintings hang on the inside face of their wall") {
    const synmov::Scene s = synmov::builtin_museum();
    const auto g = synmov::build_static_geometry(s);
    for (const auto& m : g.meshes) {
      if (g.materials[m.material].texture < 0) continue;
      // The canvas faces into the room: a point 10 cm in front of it is inside a room.
      const dvec3 c = (dvec3(m.positions[0]) + dvec3(m.positions[2])) / 2.0;
      const dvec3 front = c + 0.1 * dvec3(m.normals[0]);
      bool in_room = false;
      for (const auto& r : s.plan.rooms)
        in_room = in_room || synmov::geo::point_in_polygon(dvec2(front), r.polygon);
      CHECK(in_room);
      // ... and it stands wall_thickness / 2 + 2 cm from the wall centre line.
      double dmin = INFINITY;
      for (const auto& r : s.plan.rooms)
        dmin = std::min(dmin, synmov::geo::distance_to_boundary(dvec2(c), r.polygon));
      CHECK(dmin == doctest::Approx(0.5 * s.plan.wall_thickness + 0.02).epsilon(1e-5));
    }
  }
}
