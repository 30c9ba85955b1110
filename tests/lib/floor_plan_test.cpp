// The floor-plan layout (synmov/scene/plan_layout.h) and the 2-D geometry kit
// (synmov/base/geometry2d.h), through their public headers.
#include <doctest/doctest.h>

#include <algorithm>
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

  TEST_CASE("the museum's door openings join the rooms they lie between") {
    const synmov::Scene m = synmov::builtin_museum();
    const synmov::PlanLayout layout = synmov::plan_layout(m);
    REQUIRE(layout.doors.size() == m.plan.doors.size());
    auto room_id = [&](int r) { return m.plan.rooms[std::size_t(r)].id; };
    for (std::size_t d = 0; d < layout.doors.size(); ++d) {
      const synmov::DoorOpening& o = layout.doors[d];
      const synmov::Door& door = m.plan.doors[d];
      CAPTURE(door.id);
      REQUIRE_FALSE(o.edges.empty());
      CHECK(o.exterior == (o.rooms.size() == 1));
      CHECK(o.width == door.width);
      CHECK(o.height == door.height);
      // The inward normal points into rooms[0]; the other side is outside or the other room.
      const dvec2 in = door.at + 0.3 * o.inward, out = door.at - 0.3 * o.inward;
      CHECK(synmov::geo::point_in_polygon(in, m.plan.rooms[std::size_t(o.rooms[0])].polygon));
      CHECK_FALSE(
          synmov::geo::point_in_polygon(out, m.plan.rooms[std::size_t(o.rooms[0])].polygon));
      if (!o.exterior)
        CHECK(synmov::geo::point_in_polygon(out, m.plan.rooms[std::size_t(o.rooms[1])].polygon));
      CHECK(std::abs(synmov::geo::dot(o.u, o.inward)) < 1e-15);
      // Each cut edge holds the centre at its position along it, and the wall piece does too.
      for (const synmov::EdgeCut& c : o.edges) {
        const auto& poly = m.plan.rooms[std::size_t(c.room)].polygon;
        const dvec2 a = poly[c.edge], b = poly[(c.edge + 1) % poly.size()];
        CHECK(glm::length(a + glm::normalize(b - a) * c.s - door.at) < 1e-12);
      }
      REQUIRE(o.piece >= 0);
      const synmov::WallPiece& w = layout.walls[std::size_t(o.piece)];
      CHECK(std::find(w.doors.begin(), w.doors.end(), int(d)) != w.doors.end());
      CHECK(glm::length(w.a + glm::normalize(w.b - w.a) * o.along - door.at) < 1e-12);
    }
    auto opening = [&](const std::string& id) -> const synmov::DoorOpening& {
      for (std::size_t d = 0; d < m.plan.doors.size(); ++d)
        if (m.plan.doors[d].id == id) return layout.doors[d];
      FAIL("no door " << id);
      return layout.doors[0];
    };
    const synmov::DoorOpening& main = opening("main_entrance");
    CHECK(main.exterior);
    REQUIRE(main.rooms.size() == 1);
    CHECK(room_id(main.rooms[0]) == "entrance");
    CHECK(main.inward == dvec2(0, 1));  // the entrance lies north of its south wall
    const synmov::DoorOpening& er = opening("entrance_renaissance");
    CHECK_FALSE(er.exterior);
    REQUIRE(er.rooms.size() == 2);
    CHECK(room_id(er.rooms[0]) == "entrance");
    CHECK(room_id(er.rooms[1]) == "renaissance");
    CHECK(er.inward == dvec2(-1, 0));  // into the entrance, west of x = 10
    CHECK(opening("east_exit").exterior);
    // Pedestal footprints: one per pedestal, in exhibit order, centred on it.
    std::size_t pedestals = 0;
    for (const synmov::Exhibit& e : m.exhibits)
      pedestals += e.kind == synmov::ExhibitKind::Pedestal;
    REQUIRE(layout.pedestals.size() == pedestals);
    for (const synmov::PedestalFootprint& f : layout.pedestals) {
      const synmov::Exhibit& e = m.exhibits[std::size_t(f.exhibit)];
      CHECK(e.kind == synmov::ExhibitKind::Pedestal);
      REQUIRE(f.corners.size() == 4);
      CHECK(synmov::geo::signed_area(f.corners) == doctest::Approx(e.size.x * e.size.y));
      CHECK(glm::length(0.25 * (f.corners[0] + f.corners[1] + f.corners[2] + f.corners[3]) - e.at) <
            1e-12);
    }
  }

  TEST_CASE("a door off every wall is on no edge and refused with its JSON path") {
    synmov::Scene m = synmov::builtin_museum();
    m.plan.doors[2].at = {5, 7.5};  // half a metre inside the entrance hall
    const synmov::PlanLayout layout = synmov::plan_layout(m);
    CHECK(layout.doors[2].edges.empty());
    CHECK(layout.doors[2].rooms.empty());
    CHECK(layout.doors[2].piece == -1);
    try {
      (void)synmov::build_static_geometry(m);
      FAIL("a door off every wall was accepted");
    } catch (const synmov::SceneError& e) {
      CHECK(e.json_path() == "/floor_plan/doors/2/at");
      CHECK(e.reason().find("not on any wall") != std::string::npos);
    }
    // Within the tolerance of its wall it is on it.
    m.plan.doors[2].at = {5, 8 - 0.5 * synmov::kOnWallTolerance};
    CHECK(synmov::plan_layout(m).doors[2].edges.size() == 2);
  }

  TEST_CASE("geometry kit: degenerate segments") {
    using namespace synmov::geo;
    const dvec2 a{1, 1};
    double t = -1;
    CHECK(closest_on_segment({3, 4}, a, a, &t) == a);
    CHECK(t == 0);
    CHECK(point_segment_distance({4, 5}, a, a) == 5);
    CHECK(along({4, 5}, a, a) == 0);
    // A point segment meets a segment through it, and nothing else.
    CHECK(segments_intersect(a, a, {0, 0}, {2, 2}));
    CHECK_FALSE(segments_intersect(a, a, {0, 1.5}, {2, 1.5}));
    CHECK(segment_segment_distance(a, a, {0, 2}, {2, 2}) == 1);
    CHECK(segment_segment_distance({0, 2}, {2, 2}, a, a) == 1);
    // Touching, collinear overlap, parallel and proper crossing.
    CHECK(segments_intersect({0, 0}, {1, 0}, {1, 0}, {2, 5}));
    CHECK_FALSE(segments_cross({0, 0}, {1, 0}, {1, 0}, {2, 5}));
    CHECK(segments_intersect({0, 0}, {2, 0}, {1, 0}, {3, 0}));
    CHECK_FALSE(segments_intersect({0, 0}, {2, 0}, {0, 1}, {2, 1}));
    CHECK(segments_cross({0, 0}, {2, 2}, {0, 2}, {2, 0}));
    CHECK(segment_segment_distance({0, 0}, {2, 0}, {0, 1}, {2, 1}) == 1);
    // A zero-area polygon has no inside and zero area; a box from a zero axis collapses.
    const std::vector<dvec2> flat{{0, 0}, {1, 0}, {2, 0}};
    CHECK(signed_area(flat) == 0);
    CHECK_FALSE(point_in_polygon({1, 0}, flat));
    const auto b = box({0, 0}, {1, 0}, -1, 1, -0.5, 0.5);
    CHECK(signed_area(b) == 2);
    CHECK(inside_convex({1, 0.5}, b));  // on a corner: closed
    CHECK_FALSE(inside_convex_grown({1, 0.5}, b, -1e-9));
    CHECK(point_convex_distance({3, 0}, b) == 2);
    CHECK(closest_point_convex({3, 0}, b) == dvec2(1, 0));
    CHECK(segment_convex_distance({-3, 0}, {3, 0}, b) == 0);  // passes through
    CHECK(segment_hits_convex(b, {-3, 0}, {3, 0}, 0.0));
    CHECK_FALSE(segment_hits_convex(b, {-3, 0.5}, {3, 0.5}, 0.0));  // slides along an edge
    CHECK(convex_overlap(b, box({1.5, 0}, {1, 0}, -1, 1, -0.5, 0.5), 0.0));
    CHECK_FALSE(convex_overlap(b, box({2, 0}, {1, 0}, -1, 1, -0.5, 0.5), 0.0));  // touching
  }

  TEST_CASE("geometry kit: NaN gives no contact and a NaN distance, never a crash") {
    using namespace synmov::geo;
    const double nan = std::nan("");
    const dvec2 p{nan, 0};
    CHECK(std::isnan(point_segment_distance(p, {0, 0}, {1, 0})));
    // A segment with a NaN end has no positive length: it is its first end.
    CHECK(point_segment_distance({0, 0}, {0, 0}, {nan, 1}) == 0);
    CHECK_FALSE(segments_intersect(p, {1, 1}, {0, 0}, {1, 0}));
    CHECK_FALSE(segments_cross(p, {1, 1}, {0, 0}, {1, 0}));
    const std::vector<dvec2> sq{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    CHECK_FALSE(point_in_polygon(p, sq));
    CHECK_FALSE(point_in_polygon({0.5, nan}, sq));
    // The convex tests reject only on a failed comparison, so a NaN point passes them
    // (documented; callers never hold NaN positions, and validation refuses NaN input).
    CHECK(inside_convex(p, sq));
    CHECK(point_convex_distance(p, sq) == 0);
    // A plan door at NaN lies on no wall.
    synmov::Scene m = synmov::builtin_museum();
    m.plan.doors[0].at = p;
    CHECK(synmov::plan_layout(m).doors[0].edges.empty());
  }
}
