// The floor-plan layout (synmov/scene/plan_layout.h) and the 2-D geometry kit
// (synmov/base/geometry2d.h), through their public headers.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "synmov/lib.h"

using glm::dvec2;
using synmov::geo::orient;

namespace {

using Poly = std::vector<dvec2>;

Poly regular(int n, double r) {
  Poly p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    p.push_back({r * std::cos(a), r * std::sin(a)});
  }
  return p;
}

// A comb: a spine along the bottom with `teeth` teeth pointing up.
Poly comb(int teeth) {
  Poly p{{0, 0}, {2.0 * teeth - 1, 0}};
  for (int k = teeth - 1; k >= 0; --k) {
    p.push_back({2.0 * k + 1, 3});
    p.push_back({2.0 * k, 3});
    if (k > 0) {
      p.push_back({2.0 * k, 1});
      p.push_back({2.0 * k - 1, 1});
    }
  }
  return p;
}

bool in_triangle_strict(const dvec2& p, const dvec2& a, const dvec2& b, const dvec2& c) {
  return orient(a, b, p) > 1e-12 && orient(b, c, p) > 1e-12 && orient(c, a, p) > 1e-12;
}

// Checks a triangulation: counter-clockwise, non-degenerate, areas sum to the polygon's, and
// sample points inside the polygon are covered exactly once (outside: never).
void check_triangulation(const Poly& poly, std::size_t expect_max) {
  const auto tris = synmov::triangulate(poly);
  CHECK(tris.size() <= expect_max);
  CHECK(!tris.empty());
  double sum = 0;
  for (const auto& t : tris) {
    const double o = orient(poly[t[0]], poly[t[1]], poly[t[2]]);
    CHECK(o > 0);
    sum += 0.5 * o;
  }
  const double area = synmov::geo::signed_area(poly);
  CHECK(std::fabs(sum - area) <= 1e-9 * std::fabs(area));
  dvec2 lo = poly[0], hi = poly[0];
  for (const dvec2& p : poly) lo = glm::min(lo, p), hi = glm::max(hi, p);
  synmov::RandomStream rs(1, 2, 3);
  for (int i = 0; i < 2000; ++i) {
    const dvec2 p(rs.uniform(lo.x, hi.x), rs.uniform(lo.y, hi.y));
    if (synmov::geo::distance_to_boundary(p, poly) < 1e-6) continue;
    int covered = 0;
    for (const auto& t : tris) covered += in_triangle_strict(p, poly[t[0]], poly[t[1]], poly[t[2]]);
    const bool inside = synmov::geo::point_in_polygon(p, poly);
    // Points on an internal diagonal belong to no triangle strictly; allow 0 only there.
    if (inside)
      CHECK(covered <= 1);
    else
      CHECK(covered == 0);
    if (inside && covered == 0) {
      double d = INFINITY;
      for (const auto& t : tris)
        for (int k = 0; k < 3; ++k)
          d = std::min(d, synmov::geo::point_segment_distance(p, poly[t[k]], poly[t[(k + 1) % 3]]));
      CHECK(d < 1e-9);
    }
  }
}

}  // namespace

TEST_SUITE("lib") {
  TEST_CASE("ear clipping triangulates convex polygons into n - 2 triangles") {
    check_triangulation(regular(3, 1), 1);
    check_triangulation(regular(12, 2.5), 10);
    check_triangulation({{0, 0}, {4, 0}, {4, 3}, {0, 3}}, 2);
  }

  TEST_CASE("ear clipping handles concave, L-shaped and comb-shaped polygons") {
    check_triangulation({{0, 0}, {6, 0}, {6, 2}, {2, 2}, {2, 6}, {0, 6}}, 4);  // L
    check_triangulation({{0, 0}, {4, 2}, {8, 0}, {4, 6}}, 2);                  // arrow
    check_triangulation(comb(6), comb(6).size() - 2);                          // comb
    Poly star;
    for (int i = 0; i < 10; ++i) {
      const double a = 2 * std::numbers::pi * i / 10, r = i % 2 ? 1.0 : 3.0;
      star.push_back({r * std::cos(a), r * std::sin(a)});
    }
    check_triangulation(star, 8);
  }

  TEST_CASE("ear clipping leaves out collinear vertices without degenerate triangles") {
    // A rectangle with extra vertices in the middle of its edges (as where walls are shared).
    const Poly p{{0, 0}, {2, 0}, {4, 0}, {4, 1.5}, {4, 3}, {2, 3}, {0, 3}, {0, 1.5}};
    check_triangulation(p, 6);
  }

  TEST_CASE("ear clipping terminates on degenerate input") {
    // Not valid rooms (validation rejects them); the triangulator must still return.
    const Poly bowtie{{0, 0}, {4, 0}, {0, 3}, {4, 3}};
    CHECK(synmov::triangulate(bowtie).size() <= 2);
    const Poly line{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
    CHECK(synmov::triangulate(line).empty());
    const Poly nan{{0, 0}, {NAN, 0}, {1, 1}, {0, 1}};
    CHECK(synmov::triangulate(nan).size() <= 2);
  }

  TEST_CASE("polygon problems are found and located") {
    std::size_t where = 99;
    CHECK(synmov::polygon_problem({{0, 0}, {1, 0}, {1, 1}}, where).empty());
    CHECK(synmov::polygon_problem({{0, 0}, {1, 0}}, where).find("at least 3") != std::string::npos);
    CHECK(synmov::polygon_problem({{0, 0}, {4, 0}, {1, 3}, {3, 3}}, where)
              .find("self-intersecting") != std::string::npos);
    CHECK(where == 3);
    // Touching at a vertex counts as self-intersecting (the room would pinch to a point).
    CHECK(synmov::polygon_problem({{0, 0}, {4, 0}, {2, 2}, {4, 4}, {0, 4}, {2, 2}}, where)
              .find("self-intersecting") != std::string::npos);
  }

  TEST_CASE("shared walls become single pieces with a room on each side") {
    synmov::FloorPlan plan;
    plan.wall_thickness = 0.2;
    plan.rooms.push_back({"a", {{0, 0}, {5, 0}, {5, 4}, {0, 4}}});
    plan.rooms.push_back({"b", {{5, -1}, {9, -1}, {9, 4}, {5, 4}}});  // shares x = 5, 0..4
    const auto layout = synmov::plan_layout(plan, {});
    // a: 4 edges; b: 4 edges, its west edge split at (5, 0) into 2, one shared with a.
    CHECK(layout.walls.size() == 8);
    int shared = 0;
    for (const auto& w : layout.walls) shared += w.left_room >= 0 && w.right_room >= 0;
    CHECK(shared == 1);
    // No two pieces overlap along a common line.
    for (std::size_t i = 0; i < layout.walls.size(); ++i)
      for (std::size_t j = i + 1; j < layout.walls.size(); ++j) {
        const auto &p = layout.walls[i], &q = layout.walls[j];
        const bool collinear =
            std::fabs(orient(p.a, p.b, q.a)) < 1e-12 && std::fabs(orient(p.a, p.b, q.b)) < 1e-12;
        if (!collinear) continue;
        const dvec2 u = glm::normalize(p.b - p.a);
        const double p0 = 0, p1 = glm::length(p.b - p.a);
        double q0 = glm::dot(q.a - p.a, u), q1 = glm::dot(q.b - p.a, u);
        if (q0 > q1) std::swap(q0, q1);
        CHECK(std::min(p1, q1) - std::max(p0, q0) <= 1e-9);
      }
    CHECK(layout.pillars.empty());
  }

  TEST_CASE("wall corners are mitred and T-junction stems stop at the straight wall") {
    synmov::FloorPlan plan;
    plan.wall_thickness = 0.2;
    plan.rooms.push_back({"a", {{0, 0}, {4, 0}, {4, 4}, {0, 4}}});
    plan.rooms.push_back({"b", {{4, 0}, {8, 0}, {8, 4}, {4, 4}}});
    const auto layout = synmov::plan_layout(plan, {});
    for (const auto& w : layout.walls) {
      const bool vertical = w.a.x == w.b.x;
      if (vertical && w.a.x == 4) {
        // Stem of two T-junctions: both faces stop at the faces of the straight walls.
        CHECK(w.a_left == doctest::Approx(0.1));
        CHECK(w.a_right == doctest::Approx(0.1));
        CHECK(w.b_left == doctest::Approx(3.9));
      } else if (w.a == dvec2(0, 0) && w.b == dvec2(0, 4)) {
        // Outer corner (0, 0): the outside face (left of a->b, x < 0) starts half a
        // thickness before the corner, the inside face (room a) half a thickness after it.
        CHECK(w.right_room == 0);
        CHECK(w.a_left == doctest::Approx(-0.1));
        CHECK(w.a_right == doctest::Approx(0.1));
      }
    }
  }

  TEST_CASE("junctions with no straight wall get a pillar") {
    // Three rooms meeting at the origin at 120 degrees (a Y junction).
    synmov::FloorPlan plan;
    plan.wall_thickness = 0.2;
    auto dir = [](double deg) {
      const double a = deg * std::numbers::pi / 180;
      return dvec2(4 * std::cos(a), 4 * std::sin(a));
    };
    plan.rooms.push_back({"a", {{0, 0}, dir(330), dir(30), dir(90)}});
    plan.rooms.push_back({"b", {{0, 0}, dir(90), dir(150), dir(210)}});
    plan.rooms.push_back({"c", {{0, 0}, dir(210), dir(270), dir(330)}});
    const auto layout = synmov::plan_layout(plan, {});
    // The centre and the three outer ends of the shared walls are three-way junctions; the
    // outer 120-degree corners are mitred.
    CHECK(layout.pillars.size() == 4);
    int at_origin = 0;
    for (const dvec2& p : layout.pillars) at_origin += glm::length(p) < 1e-12;
    CHECK(at_origin == 1);
    const auto oct = synmov::pillar_polygon({0, 0}, 0.2);
    REQUIRE(oct.size() == 8);
    CHECK(synmov::geo::signed_area(oct) > 0);
    // Its inscribed circle is half a wall thickness.
    CHECK(synmov::geo::distance_to_boundary({0, 0}, oct) == doctest::Approx(0.1));
  }
}
