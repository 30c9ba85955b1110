// Numerical stability of the co-field dynamics: no NaN or Inf, zero wall crossings (checked by
// an independent exact test every step), caps, a bound on overlap, thread independence, and
// clear errors on bad input.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "crowd_test_util.h"

using namespace synmov::crowd;
using crowd_test::Box;
using crowd_test::CrossingChecker;
using crowd_test::StepChecker;

namespace {

// Stated overlap bounds (docs/crowd.md): two people's discs never overlap by more than this
// share of a diameter in flowing crowds (counterflow, doors, any dt), and in a crowd crushed
// into a dead end by a leader that keeps pulling, 1.
constexpr double kOverlapBound = 0.20;
constexpr double kCrushOverlapBound = 0.40;

// Counterflow in a closed corridor 20 x 3 m: n agents each way, goals at the far ends.
std::unique_ptr<CrowdCore> counterflow(int n, const std::vector<Box>& boxes, CrowdParams P = {}) {
  auto map = crowd_test::make_map(boxes);
  auto core = std::make_unique<CrowdCore>(map, nullptr, P, 3);
  const int east = core->add_group({19.5, 1.5}), west = core->add_group({0.5, 1.5});
  for (int k = 0; k < n; ++k) {
    const double y = 0.4 + (k % 4) * 0.73, x = 1.0 + (k / 4) * 0.7;
    core->add_agent({x, y}, {0, 0}, east, 1.3);
    core->add_agent({19 - x, y}, {0, 0}, west, 1.3);
  }
  return core;
}

// Six groups of 25 in two rooms joined by a 1 m door, leaders in the second room: walls,
// mates and trails all seen through rays.
std::unique_ptr<CrowdCore> two_room_groups(CrowdParams P = {}) {
  auto core =
      std::make_unique<CrowdCore>(crowd_test::make_map(crowd_test::two_rooms(1.0)), nullptr, P, 11);
  for (int g = 0; g < 6; ++g) {
    const int gi = core->add_group({15 + (g % 3), 2 + g});
    for (int k = 0; k < 25; ++k)
      core->add_agent({0.5 + (k % 5) * 0.8 + (g / 3) * 4.5, 0.5 + (k / 5) * 0.6 + (g % 3) * 3.1},
                      {0, 0}, gi, 1.2);
  }
  return core;
}

}  // namespace

TEST_SUITE("crowd") {
  TEST_CASE(
      "counterflow stays finite, inside the walls and within the caps for dt from 1 ms to 0.5 s") {
    const auto boxes = crowd_test::corridor(20, 3);
    for (double dt : {0.001, 0.01, 0.04, 0.1, 0.25, 0.5}) {
      CAPTURE(dt);
      auto core = counterflow(12, boxes);
      CrossingChecker walls{boxes, core->params().radius};
      StepChecker inv;
      const double T = dt < 0.005 ? 3.0 : 30.0;  // 1 ms: 3000 steps
      crowd_test::run_checked(*core, int(std::lround(T / dt)), dt, &walls, &inv);
      CHECK(inv.non_finite == 0);
      CHECK(walls.crossings == 0);
      CHECK(walls.too_close == 0);
      CHECK(inv.speed_over == 0);
      CHECK(inv.accel_over == 0);
      CHECK(inv.max_overlap < kOverlapBound);
      MESSAGE("dt " << dt << ": max overlap " << inv.max_overlap << " of a diameter");
    }
  }

  TEST_CASE("people spawned on top of each other separate without NaN") {
    auto map = crowd_test::make_map(crowd_test::corridor(10, 10));
    CrowdCore core(map, nullptr, CrowdParams{}, 5);
    const int g = core.add_group({5, 5});
    for (int k = 0; k < 12; ++k) core.add_agent({5, 5}, {0, 0}, g, 1.2);
    StepChecker inv;
    CrossingChecker walls{crowd_test::corridor(10, 10), 0.25};
    crowd_test::run_checked(core, 250, 0.04, &walls, &inv);
    CHECK(inv.non_finite == 0);
    CHECK(walls.crossings == 0);
    StepChecker last;
    last.check(core, {}, {}, 0.04);
    // After 10 s around a standing-still leader spot: no pair closer than 60% of a diameter.
    CHECK(last.min_distance > 0.6 * 0.5);
  }

  TEST_CASE("two-phase stepping gives bit-identical states on 1, 2 and 8 threads") {
    auto build = [] { return two_room_groups(); };
    std::string hashes[3];
    const int threads[3] = {1, 2, 8};
    std::uint64_t rays = 0;
    for (int t = 0; t < 3; ++t) {
      auto core = build();
      for (int s = 0; s < 150; ++s) core->step(0.04, threads[t]);
      hashes[t] = core->state_hash();
      if (t == 0) rays = core->total_stats().rays;
    }
    CHECK(rays > 0);  // walls, mates and trail were all seen through rays
    CHECK(hashes[0] == hashes[1]);
    CHECK(hashes[0] == hashes[2]);
  }

  TEST_CASE("the bounded neighbour search gives the trajectories of the exhaustive one") {
    // The early stops (ring bounds on people's keys and mates' distances) and the square-root-
    // free rejection must never drop someone the full scan would select: same bits, fewer
    // people examined. Two crowds: groups with walls, mates and trails in museum units, and a
    // converging circle in RVO2's units whose central jam fills the selections.
    auto rooms = [](bool exhaustive) {
      CrowdParams P;
      P.exhaustive_neighbour_search = exhaustive;
      auto core = two_room_groups(P);
      for (int s = 0; s < 150; ++s) core->step(0.04, 2);
      return core;
    };
    auto circle = [](bool exhaustive) {
      CrowdParams P;
      P.exhaustive_neighbour_search = exhaustive;
      P.radius = 1.5;
      P.neighbour_range = 15;
      P.max_mates = 0;
      P.collision_gain = 12;
      P.collision_tau = 2.5;
      auto core = std::make_unique<CrowdCore>(nullptr, nullptr, P, 1);
      const int n = 160;
      for (int k = 0; k < n; ++k) {
        const double a = 2 * 3.14159265358979323846 * k / n;
        const glm::dvec2 p(40 * std::cos(a), 40 * std::sin(a));
        core->add_agent(p, {0, 0}, core->add_group(-p), 1.0);
      }
      for (int s = 0; s < 240; ++s) core->step(0.25, 2);
      return core;
    };
    for (int which = 0; which < 2; ++which) {
      CAPTURE(which);
      auto bounded = which == 0 ? rooms(false) : circle(false);
      auto full = which == 0 ? rooms(true) : circle(true);
      CHECK(bounded->state_hash() == full->state_hash());
      CHECK(bounded->total_stats().candidates < full->total_stats().candidates);
    }
  }

  TEST_CASE("a group whose leader went out of sight follows its memory through the door") {
    const auto boxes = crowd_test::two_rooms(1.0);
    auto map = crowd_test::make_map(boxes);
    CrowdCore core(map, nullptr, CrowdParams{}, 2);
    const int g = core.add_group({5, 2});
    for (int k = 0; k < 6; ++k)
      core.add_agent({2 + (k % 3) * 0.8, 2 + (k / 3) * 0.8}, {0, 0}, g, 1.4);
    // The leader walks to the door, through it and to the far corner of room B, then stands
    // there; from room A it is behind the wall for most of the time.
    crowd_test::LeaderPath leader({{5, 2}, {9, 5}, {11.5, 5}, {19, 1}});
    CrossingChecker walls{boxes, 0.25};
    StepChecker inv;
    for (int s = 0; s < 1500; ++s) {
      leader.advance(0.04);
      leader.drive(core, g);
      crowd_test::run_checked(core, 1, 0.04, &walls, &inv);
    }
    CHECK(walls.crossings == 0);
    CHECK(inv.non_finite == 0);
    const auto& a = core.agents();
    int in_b = 0;
    for (std::size_t i = 0; i < a.size(); ++i) in_b += a.x[i] > 10.2 + 0.25;
    CHECK(in_b == 6);
  }

  TEST_CASE("a crowd passes a narrow door without crossing walls") {
    const auto boxes = crowd_test::two_rooms(0.7);  // 0.2 m to spare for a 0.5 m body
    auto map = crowd_test::make_map(boxes);
    CrowdCore core(map, nullptr, CrowdParams{}, 4);
    // The leader leads from the middle of room A through the door to room B and stands there.
    crowd_test::LeaderPath leader({{5, 5}, {9.5, 5}, {11, 5}, {15, 5}});
    const int g = core.add_group(leader.at);
    for (int k = 0; k < 20; ++k)
      core.add_agent({3 + (k % 5) * 0.9, 3 + (k / 5) * 0.9}, {0, 0}, g, 1.2);
    CrossingChecker walls{boxes, 0.25};
    StepChecker inv;
    for (int s = 0; s < 1500; ++s) {
      leader.advance(0.04);
      leader.drive(core, g);
      crowd_test::run_checked(core, 1, 0.04, &walls, &inv);
    }
    CHECK(walls.crossings == 0);
    CHECK(walls.too_close == 0);
    CHECK(inv.non_finite == 0);
    CHECK(inv.max_overlap < kOverlapBound);
    int through = 0;
    for (std::size_t i = 0; i < core.agents().size(); ++i) through += core.agents().x[i] > 10.45;
    CHECK(through >= 15);
  }

  TEST_CASE("a crowd pushed into a dead-end room stays finite and inside") {
    // A corridor 2 m wide ending in a closed 4 x 4 room; the goal is in its far corner.
    const std::vector<Box> boxes = {{-0.2, -0.2, 12.2, 0}, {-0.2, 2, 8, 2.2},  {-0.2, 0, 0, 2},
                                    {8, 2, 8.2, 4.2},      {12, 0, 12.2, 4.2}, {8, 4, 12.2, 4.2}};
    auto map = crowd_test::make_map(boxes);
    CrowdCore core(map, nullptr, CrowdParams{}, 9);
    const int g = core.add_group({11.5, 3.5});
    for (int k = 0; k < 40; ++k)
      core.add_agent({0.5 + (k / 3) * 0.6, 0.4 + (k % 3) * 0.6}, {0, 0}, g, 1.5);
    CrossingChecker walls{boxes, 0.25};
    StepChecker inv;
    crowd_test::run_checked(core, 1000, 0.1, &walls, &inv);
    CHECK(inv.non_finite == 0);
    CHECK(walls.crossings == 0);
    CHECK(walls.too_close == 0);
    CHECK(inv.speed_over == 0);
    CHECK(inv.max_overlap < kCrushOverlapBound);
  }

  TEST_CASE("one agent and two thousand agents step without NaN") {
    for (int n : {1, 2000}) {
      CAPTURE(n);
      const auto boxes = crowd_test::corridor(60, 60);
      auto map = crowd_test::make_map(boxes);
      CrowdCore core(map, nullptr, CrowdParams{}, 1);
      const int g = core.add_group({30, 30});
      for (int k = 0; k < n; ++k)
        core.add_agent({1 + (k % 45) * 1.3, 1 + (k / 45) * 1.3}, {0, 0}, g, 1.2);
      StepChecker inv;
      CrossingChecker walls{boxes, 0.25};
      crowd_test::run_checked(core, 20, 0.25, &walls, n == 1 ? &inv : nullptr, 2);
      inv.check(core, {}, {}, 0.25);
      CHECK(inv.non_finite == 0);
      CHECK(walls.crossings == 0);
    }
  }

  TEST_CASE("bad input gives clear errors") {
    auto map = crowd_test::make_map({{0, 0, 1, 1}});
    CrowdCore core(map, nullptr, CrowdParams{});
    const int g = core.add_group({5, 5});
    CHECK_THROWS_WITH_AS(core.add_agent({0.5, 0.5}, {0, 0}, g, 1.2),
                         doctest::Contains("inside obstacle 'box 0'"), synmov::Error);
    CHECK_THROWS_WITH_AS(core.add_agent({1.1, 0.5}, {0, 0}, g, 1.2),
                         doctest::Contains("within its radius of obstacle 'box 0'"), synmov::Error);
    CHECK_THROWS_WITH_AS(core.add_agent({3, 3}, {0, 0}, g, -1.0),
                         doctest::Contains("preferred speed -1"), synmov::Error);
    CHECK_THROWS_WITH_AS(core.add_agent({3, 3}, {0, 0}, 7, 1.0),
                         doctest::Contains("unknown group 7"), synmov::Error);
    CHECK_THROWS_WITH_AS(core.add_agent({NAN, 3}, {0, 0}, g, 1.0), doctest::Contains("not finite"),
                         synmov::Error);
    CHECK_THROWS_WITH_AS(core.step(0.0), doctest::Contains("dt"), synmov::Error);
    CHECK_THROWS_WITH_AS(core.step(0.04, 0), doctest::Contains("threads"), synmov::Error);
    CrowdParams bad;
    bad.radius = -0.1;
    CHECK_THROWS_WITH_AS(CrowdCore(map, nullptr, bad), doctest::Contains("CrowdParams::radius"),
                         synmov::Error);
    bad = CrowdParams{};
    bad.max_speed = NAN;
    CHECK_THROWS_WITH_AS(CrowdCore(map, nullptr, bad), doctest::Contains("CrowdParams::max_speed"),
                         synmov::Error);
  }

  TEST_CASE("head-on walkers pass each other by keeping right") {
    auto map = std::make_shared<ObstacleMap>();
    map->finalize();
    CrowdCore core(map, nullptr, CrowdParams{});
    const int ga = core.add_group({10, 0}), gb = core.add_group({0, 0});
    core.add_agent({0, 0}, {1.2, 0}, ga, 1.2);
    core.add_agent({10, 0}, {-1.2, 0}, gb, 1.2);
    StepChecker inv;
    crowd_test::run_checked(core, 500, 0.04, nullptr, &inv);
    CHECK(inv.min_distance > 0.45);  // they never touched (2 r = 0.5 m) by more than 10%
    CHECK(core.agents().x[0] > 9.0);
    CHECK(core.agents().x[1] < 1.0);
  }

  TEST_CASE("two people stuck face to face step aside and pass") {
    // Spawned touching, exactly in line, each with its target behind the other: the collision
    // field sees no relative motion to steer by at first; the sidestep of a blocked head-on
    // pair gets them past each other within 1.6 s (measured 1.44 s; without it 1.88 s).
    auto map = std::make_shared<ObstacleMap>();
    map->finalize();
    CrowdCore core(map, nullptr, CrowdParams{});
    const int ga = core.add_group({6, 0}), gb = core.add_group({-6, 0});
    core.add_agent({-0.25, 0}, {0, 0}, ga, 1.2);
    core.add_agent({0.25, 0}, {0, 0}, gb, 1.2);
    StepChecker inv;
    int passed = -1;
    for (int s = 0; s < 400; ++s) {
      core.step(0.04);
      inv.check(core, {}, {}, 0.04);
      if (passed < 0 && core.agents().x[0] > core.agents().x[1] + 0.5) passed = s + 1;
    }
    CHECK(passed > 0);
    CHECK(passed <= 40);
    CHECK(inv.non_finite == 0);
    CHECK(core.agents().x[0] > 5.0);
    CHECK(core.agents().x[1] < -5.0);
  }

  TEST_CASE("an agent pressed into a corner loses its velocity into both walls") {
    // Leader beyond the corner of a closed room: the agent ends up pinned in the corner, and its
    // velocity must not keep pointing into either wall (neighbours would read a pinned person
    // as walking away at full speed).
    const auto boxes = crowd_test::corridor(4, 4);
    auto map = crowd_test::make_map(boxes);
    const auto c = map->clip_move({3.5, 3.5}, {4.5, 4.2}, 0.25, 1e-3);
    CHECK(c.contact);
    CHECK(std::abs(c.normal.x) + std::abs(c.normal.y) == doctest::Approx(1.0));
    CHECK(std::abs(c.normal2.x) + std::abs(c.normal2.y) == doctest::Approx(1.0));
    CHECK(c.normal.x * c.normal2.x + c.normal.y * c.normal2.y == doctest::Approx(0.0));
    CrowdParams P;
    P.collision_gain = 0;  // no soft wall field: only the swept clip holds the agent
    CrowdCore core(map, nullptr, P);
    const int g = core.add_group({10, 10});
    core.add_agent({2, 2}, {0, 0}, g, 1.2);
    StepChecker inv;
    CrossingChecker walls{boxes, 0.25};
    crowd_test::run_checked(core, 200, 0.04, &walls, &inv);
    const auto& a = core.agents();
    CHECK(a.x[0] > 4 - 0.25 - 2e-3);
    CHECK(a.y[0] > 4 - 0.25 - 2e-3);
    CHECK(std::hypot(a.vx[0], a.vy[0]) < 1e-9);
    CHECK(walls.crossings == 0);
  }
}
