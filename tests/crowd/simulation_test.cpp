// CrowdSimulation: visitor groups of a scene entering at their door and time, following their
// leader (fields/) to what they like, standing and looking at it (characters/), deterministic
// on any thread count, with clear errors on bad groups.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <set>

#include "crowd_test_util.h"

using namespace synmov::crowd;

namespace {

synmov::Scene two_room_scene() {
  synmov::Scene s;
  s.source = "<test scene>";
  s.seed = 42;
  s.plan.wall_thickness = 0.2;
  s.plan.wall_height = 3.0;
  s.plan.rooms.push_back({"a", {{0, 0}, {8, 0}, {8, 6}, {0, 6}}});
  s.plan.rooms.push_back({"b", {{8, 0}, {16, 0}, {16, 6}, {8, 6}}});
  s.plan.doors.push_back({"in", {0, 3}, 1.2, 2.2});
  s.plan.doors.push_back({"ab", {8, 3}, 1.4, 2.2});
  synmov::Exhibit e;
  e.id = "statue";
  e.room = "b";
  e.at = {12, 3};
  e.size = {0.8, 0.8};
  e.height = 1.0;
  e.labels = {"sculpture"};
  s.exhibits.push_back(e);
  synmov::VisitorGroup g;
  g.id = "fans";
  g.size = 4;
  g.tastes = {{"sculpture", 1.0}};
  g.entry_time = 0;
  g.entry_door = "in";
  g.time_budget = 300;
  g.speed = 1.0;
  s.groups.push_back(g);
  g.id = "late";
  g.size = 2;
  g.entry_time = 5;
  s.groups.push_back(g);
  return s;
}

std::vector<crowd_test::Box> boxes_of(const ObstacleMap& m) {
  std::vector<crowd_test::Box> out;
  for (const auto& o : m.obstacles()) {
    crowd_test::Box b{1e300, 1e300, -1e300, -1e300};
    for (const auto& p : o.polygon)
      b.x0 = std::min(b.x0, p.x), b.y0 = std::min(b.y0, p.y), b.x1 = std::max(b.x1, p.x),
      b.y1 = std::max(b.y1, p.y);
    out.push_back(b);
  }
  return out;
}

}  // namespace

TEST_SUITE("crowd") {
  TEST_CASE("groups enter at their time and door, reach what they like and look at it") {
    const synmov::Scene s = two_room_scene();
    SimulationOptions opt;
    opt.animate = false;
    CrowdSimulation sim(s, nullptr, opt);
    crowd_test::CrossingChecker walls{boxes_of(sim.core().obstacles()), opt.params.radius};
    int late_before = 0, late_after = 0;
    std::set<std::uint32_t> ids;
    int near = 0, facing = 0;
    std::map<std::uint32_t, glm::dvec2> last_seen;
    for (int k = 0; k < 1500; ++k) {
      const auto x0 = sim.core().agents().x, y0 = sim.core().agents().y;
      sim.step(0.04);
      const auto& a = sim.core().agents();
      for (std::size_t i = 0; i < x0.size(); ++i) walls.check(x0[i], y0[i], a.x[i], a.y[i]);
      for (const AgentView& v : sim.agents()) last_seen[v.id] = v.position;
      for (const AgentView& v : sim.agents()) {
        ids.insert(v.id);
        CHECK(v.id >= 1);
        CHECK(std::isfinite(v.position.x));
        if (v.group == 1) (sim.time() < 5.0 ? late_before : late_after)++;
      }
      // 28 s in: the leader has been standing at the statue for a while (its interest lasts
      // about 20 s at fields' default fruition rate, then the group leaves).
      if (k == 700)
        for (const AgentView& v : sim.agents()) {
          const glm::dvec2 d = glm::dvec2(12, 3) - v.position;
          if (std::hypot(d.x, d.y) < 3.0) ++near;
          const double err = std::remainder(std::atan2(d.y, d.x) - v.heading, 2 * M_PI);
          if (std::hypot(v.velocity.x, v.velocity.y) < 0.15 && std::abs(err) < 0.6) ++facing;
          CHECK(v.dominant_exhibit == 0);
        }
    }
    CHECK(ids.size() == 6);
    CHECK(late_before == 0);
    CHECK(late_after > 0);
    CHECK(walls.crossings == 0);
    CHECK(walls.too_close == 0);
    // At the end the visit is over and everybody has left through the entry door: each was
    // last seen beyond its wall line (x = 0), in front of the opening.
    CHECK(sim.agents().empty());
    CHECK(last_seen.size() == 6);
    for (const auto& [id, p] : last_seen) {
      CHECK(p.x < 0.0);
      CHECK(std::abs(p.y - 3.0) < 0.6);
    }
    CHECK(near >= 5);
    CHECK(facing >= 3);
  }

  TEST_CASE("members appear one after another outside their door and walk in through it") {
    const synmov::Scene s = two_room_scene();  // door "in" at (0, 3), 1.2 m, room a at x > 0
    SimulationOptions opt;
    opt.animate = false;
    CrowdSimulation sim(s, nullptr, opt);
    crowd_test::CrossingChecker walls{boxes_of(sim.core().obstacles()), opt.params.radius};
    const double face = 0.5 * s.plan.wall_thickness, half_gap = 0.6;
    std::map<std::uint32_t, double> first_time;
    std::map<std::uint32_t, int> crossings;
    for (int k = 0; k < 300; ++k) {
      const auto x0 = sim.core().agents().x, y0 = sim.core().agents().y;
      sim.step(0.04);
      const auto& a = sim.core().agents();
      for (std::size_t i = 0; i < x0.size(); ++i) {
        walls.check(x0[i], y0[i], a.x[i], a.y[i]);
        // Crossing the wall line x = 0: only through the opening, clear of both jambs.
        if (x0[i] < 0.0 && a.x[i] >= 0.0) {
          const double y = y0[i] + (a.y[i] - y0[i]) * (0.0 - x0[i]) / (a.x[i] - x0[i]);
          CHECK(std::abs(y - 3.0) <= half_gap - opt.params.radius + 1e-9);
          ++crossings[a.id[i]];
        }
      }
      for (const AgentView& v : sim.agents()) {
        if (v.group != 0 || first_time.count(v.id)) continue;
        first_time[v.id] = sim.time();
        // First seen beyond the wall, on the far side from the room, in front of the door.
        CHECK(v.position.x < -face - opt.params.radius);
        CHECK(std::abs(v.position.y - 3.0) < half_gap);
      }
    }
    REQUIRE(first_time.size() == 4);
    double last = -1.0;
    for (const auto& [id, t] : first_time) {
      CHECK(t > last);  // one after another, in id order
      last = t;
      CHECK(crossings[id] == 1);
    }
    for (const AgentView& v : sim.agents())
      if (v.group == 0) CHECK(v.position.x > face + opt.params.radius);  // all inside
    CHECK(walls.crossings == 0);
    CHECK(walls.too_close == 0);
  }

  TEST_CASE("the scene simulation is bit-identical on 1 and 2 threads") {
    const synmov::Scene s = two_room_scene();
    std::string h[2];
    for (int t = 0; t < 2; ++t) {
      SimulationOptions opt;
      opt.animate = false;
      opt.threads = t + 1;
      CrowdSimulation sim(s, nullptr, opt);
      for (int k = 0; k < 400; ++k) sim.step(0.04);
      h[t] = sim.core().state_hash();
    }
    CHECK(h[0] == h[1]);
  }

  TEST_CASE("posed meshes carry the person ids") {
    const synmov::Scene s = two_room_scene();
    CrowdSimulation sim(s, nullptr, {});
    for (int k = 0; k < 50; ++k) sim.step(0.04);
    std::vector<synmov::Mesh> meshes;
    std::vector<synmov::Material> mats;
    sim.posed_meshes(meshes, mats);
    REQUIRE_FALSE(meshes.empty());
    std::set<std::uint16_t> inst;
    for (const auto& m : meshes) inst.insert(m.instance_id);
    CHECK(inst.size() == sim.agents().size());
    CHECK(*inst.begin() >= 1);
    for (const AgentView& v : sim.agents()) CHECK_FALSE(v.anim_name.empty());
  }

  TEST_CASE("bad visitor groups give clear errors") {
    synmov::Scene s = two_room_scene();
    s.groups[0].speed = -1.0;
    CHECK_THROWS_WITH_AS(CrowdSimulation(s, nullptr, {}), doctest::Contains("/groups/0/speed"),
                         synmov::SceneError);
    s = two_room_scene();
    s.groups[1].entry_door = "nowhere";
    CHECK_THROWS_WITH_AS(CrowdSimulation(s, nullptr, {}), doctest::Contains("nowhere"),
                         synmov::Error);
    s = two_room_scene();
    s.groups[0].tastes = {{"opera", 1.0}};
    CHECK_THROWS_WITH_AS(CrowdSimulation(s, nullptr, {}),
                         doctest::Contains("no reachable exhibit of interest"), synmov::Error);
    s = two_room_scene();
    s.groups[0].size = 0;
    CHECK_THROWS_WITH_AS(CrowdSimulation(s, nullptr, {}), doctest::Contains("/groups/0/size"),
                         synmov::SceneError);
  }
}
