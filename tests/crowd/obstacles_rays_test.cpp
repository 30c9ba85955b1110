// Obstacles, the swept clip (the hard no-crossing guarantee) and the Embree ray wrapper.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "crowd_test_util.h"

using namespace synmov::crowd;
using crowd_test::Box;

TEST_SUITE("crowd") {
  TEST_CASE("obstacle polygons must be convex, finite and non-degenerate") {
    ObstacleMap m;
    CHECK_THROWS_WITH_AS(m.add_polygon({{0, 0}, {2, 0}, {1, 0.2}, {2, 2}, {0, 2}}, "dent"),
                         doctest::Contains("'dent' is not convex"), synmov::Error);
    CHECK_THROWS_WITH_AS(m.add_polygon({{0, 0}, {1, 1}, {2, 2}}, "flat"),
                         doctest::Contains("zero area"), synmov::Error);
    CHECK_THROWS_AS(m.add_polygon({{0, 0}, {NAN, 0}, {1, 1}}, "nan"), synmov::Error);
    // Clockwise input is accepted and turned counter-clockwise.
    m.add_polygon({{0, 0}, {0, 1}, {1, 1}, {1, 0}}, "cw");
    m.finalize();
    CHECK(m.clearance({0.5, 0.5}, 1.0) == 0.0);
    CHECK(m.clearance({2.0, 0.5}, 2.0) == doctest::Approx(1.0));
  }

  TEST_CASE("a move straight into a wall stops within epsilon outside the radius") {
    auto map = crowd_test::make_map({{10, -5, 10.2, 5}});
    const double r = 0.25, eps = 1e-3;
    const auto c = map->clip_move({5, 0}, {20, 0}, r, eps);
    CHECK(c.contact);
    CHECK(c.position.x <= 10 - r - eps + 1e-9);
    CHECK(c.position.x >= 10 - r - eps - 1e-6);
    CHECK(c.normal.x == doctest::Approx(-1.0));
  }

  TEST_CASE("a slanted move into a wall slides along it") {
    auto map = crowd_test::make_map({{10, -50, 10.2, 50}});
    const auto c = map->clip_move({9, 0}, {11, 2}, 0.25, 1e-3);
    CHECK(c.contact);
    CHECK(c.position.x < 10 - 0.25);
    CHECK(c.position.y == doctest::Approx(2.0).epsilon(1e-6));
  }

  TEST_CASE("random moves of any length never cross or touch a wall") {
    const auto boxes = crowd_test::two_rooms(0.8);
    auto map = crowd_test::make_map(boxes);
    crowd_test::CrossingChecker chk{boxes, 0.25};
    synmov::RandomStream rs(7, 1);
    int moves = 0;
    glm::dvec2 p(5, 5);
    while (moves < 20000) {
      const double len = std::pow(10.0, rs.uniform(-4, 1.5));  // 0.1 mm to 30 m
      const double ang = rs.uniform(0, 6.283185307179586);
      const glm::dvec2 q = p + len * glm::dvec2(std::cos(ang), std::sin(ang));
      const auto c = map->clip_move(p, q, 0.25, 1e-3);
      chk.check(p.x, p.y, c.position.x, c.position.y);
      p = c.position;
      ++moves;
    }
    CHECK(chk.crossings == 0);
    CHECK(chk.too_close == 0);
    CHECK(chk.min_clearance >= 0.25 - 1e-9);
  }

  TEST_CASE("obstacles from a floor plan cut door openings and close corners") {
    synmov::Scene s;
    s.plan.wall_thickness = 0.2;
    s.plan.rooms.push_back({"a", {{0, 0}, {6, 0}, {6, 4}, {0, 4}}});
    s.plan.doors.push_back({"d", {6, 2}, 1.2, 2.2});
    synmov::Exhibit e;
    e.id = "e";
    e.at = {3, 2};
    e.size = {1, 0.5};
    e.yaw = 0.5;
    s.exhibits.push_back(e);
    const ObstacleMap m = ObstacleMap::from_scene(s);
    // 4 edges, one split by the door, plus the pedestal.
    CHECK(m.obstacles().size() == 6);
    CHECK(m.clearance({6.0, 2.0}, 1.0) == doctest::Approx(0.6));  // middle of the opening
    CHECK(m.clearance({0.0, 0.0}, 1.0) == 0.0);                   // corner is closed
    CHECK(m.clearance({-0.09, -0.09}, 1.0) == 0.0);
    CHECK(m.clearance({3.0, 2.0}, 1.0) == 0.0);  // inside the pedestal
  }

  TEST_CASE("ray hits are recomputed in double on the triangle Embree reports") {
    auto map = crowd_test::make_map({{10, -5, 10.2, 5}});
    RayScene rays = obstacle_ray_scene(*map, 3.0);
    CHECK(rays.triangle_count() == 8);
    const auto h = rays.intersect({1.1, 0.3, 0.5}, {1, 0, 0}, 100);
    REQUIRE(h.has_value());
    CHECK(h->distance == 10 - 1.1);  // exact in double: float box corners are exact here
    CHECK(h->normal.x == -1.0);
    const double s = std::sqrt(0.5);
    const auto h2 = rays.intersect({7, 0, 0.5}, {s, s, 0}, 100);
    REQUIRE(h2.has_value());
    CHECK(h2->distance == doctest::Approx(3.0 / s).epsilon(1e-14));
    CHECK_FALSE(rays.intersect({1, 0, 0.5}, {1, 0, 0}, 5.0).has_value());  // beyond tmax
    CHECK_FALSE(rays.intersect({1, 0, 0.5}, {-1, 0, 0}, 100).has_value());
    CHECK_FALSE(rays.intersect({1, 0, 3.5}, {1, 0, 0}, 100).has_value());  // above the wall
  }

  TEST_CASE("occlusion rays see through a door and not through a wall") {
    auto map = crowd_test::make_map(crowd_test::two_rooms(1.0));
    RayScene rays = obstacle_ray_scene(*map, 3.0);
    CHECK_FALSE(rays.occluded({5, 5, 1.6}, {15, 5, 1.6}));
    CHECK(rays.occluded({5, 2, 1.6}, {15, 2, 1.6}));
    CHECK_FALSE(rays.occluded({5, 2, 1.6}, {5, 2, 1.6}));  // zero length
  }

  TEST_CASE("rays work on static geometry meshes") {
    synmov::StaticGeometry g;
    synmov::Mesh m;
    m.name = "wall";
    m.positions = {{4, -1, 0}, {4, 1, 0}, {4, 1, 3}, {4, -1, 3}};
    m.indices = {0, 1, 2, 0, 2, 3};
    g.meshes.push_back(m);
    RayScene rays(g);
    const auto h = rays.intersect({0, 0, 1}, {1, 0, 0}, 10);
    REQUIRE(h.has_value());
    CHECK(h->distance == 4.0);
    CHECK(h->normal.x == -1.0);
    g.meshes[0].indices.push_back(99);
    g.meshes[0].indices.push_back(0);
    g.meshes[0].indices.push_back(1);
    CHECK_THROWS_WITH_AS(RayScene{g}, doctest::Contains("mesh 'wall'"), synmov::Error);
  }
}
