// world/: placed people follow tracks routed on the floor plan (issue 17): they never come
// closer than their body radius to a wall, a velocity walker stops at the wall, routes that
// cannot be walked are refused naming the file, the person and the field.
#include <doctest/doctest.h>

#include <cmath>
#include <set>
#include <string>

#include <synmov/world.h>

namespace {

using synmov::Scene;

// Distance from p to the nearest wall, metres, straight from the plan layout (independent of
// the router's obstacles): each solid stretch of a room edge is a box of the wall thickness
// centred on the edge, lengthened by half a thickness where it ends at a vertex.
double wall_distance(const synmov::Scene& s, const synmov::PlanLayout& layout, glm::dvec2 p) {
  const double h = 0.5 * s.plan.wall_thickness;
  double d = INFINITY;
  for (const synmov::EdgeWall& w : layout.edge_walls) {
    const double lo = w.s0 - (w.at_vertex0 ? h : 0.0), hi = w.s1 + (w.at_vertex1 ? h : 0.0);
    const glm::dvec2 q = p - w.a;
    const double along = glm::dot(q, w.u), across = std::fabs(q.x * w.u.y - q.y * w.u.x);
    const double ea = std::max({lo - along, along - hi, 0.0}), ec = std::max(across - h, 0.0);
    d = std::min(d, std::sqrt(ea * ea + ec * ec));
  }
  return d;
}

int room_of(const Scene& s, glm::dvec2 p) {
  for (std::size_t i = 0; i < s.plan.rooms.size(); ++i) {
    const auto& poly = s.plan.rooms[i].polygon;
    bool in = false;
    for (std::size_t k = 0, j = poly.size() - 1; k < poly.size(); j = k++)
      if ((poly[k].y > p.y) != (poly[j].y > p.y) &&
          p.x < (poly[j].x - poly[k].x) * (p.y - poly[k].y) / (poly[j].y - poly[k].y) + poly[k].x)
        in = !in;
    if (in) return int(i);
  }
  return -1;
}

// The museum with its visitor groups removed: placed people only, fast to step.
Scene museum_placed_only() {
  Scene s = synmov::builtin_museum();
  s.groups.clear();
  return s;
}

// A single 10 x 8 room with one person described by `person` (JSON object text), plus a second
// closed room (no door) at x in [20, 30].
std::string one_room_scene(const std::string& person) {
  return R"({"name": "t", "floor_plan": {"wall_thickness": 0.2, "rooms": [
      {"id": "a", "polygon": [[0, 0], [10, 0], [10, 8], [0, 8]]},
      {"id": "closed", "polygon": [[20, 0], [30, 0], [30, 8], [20, 8]]}],
    "doors": [{"id": "d", "at": [5, 0], "width": 1.4}]},
    "exhibits": [{"id": "box", "kind": "pedestal", "room": "a", "at": [5, 4], "size": [1, 1]}],
    "people": [)" +
         person + "]}";
}

std::string error_of(const std::string& text) {
  try {
    synmov::parse_scene(text, "routes.json");
  } catch (const synmov::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_SUITE("world") {
  TEST_CASE("the museum's placed people never come within their radius of a wall (3000 frames)") {
    const Scene scene = museum_placed_only();
    const synmov::PlanLayout layout = synmov::plan_layout(scene);
    const double keep = synmov::kPlacedPersonRadius;
    synmov::WorldOptions wo;
    wo.texel_size = 0;
    wo.bake_cache = "";
    synmov::World world(scene, wo);
    std::set<int> guard_rooms;
    std::set<std::string> guard_anims;
    glm::dvec2 last{0.0};
    double min_distance = INFINITY;
    for (int f = 0; f <= 3000; ++f) {
      const synmov::FrameContent c = world.people_at(f);
      REQUIRE(c.people.size() == scene.people.size());
      for (const synmov::PersonState& p : c.people) {
        min_distance = std::min(min_distance, wall_distance(scene, layout, p.position));
        REQUIRE(room_of(scene, p.position) >= 0);
        if (scene.people[std::size_t(p.placement)].id != "guard") continue;
        guard_rooms.insert(room_of(scene, p.position));
        guard_anims.insert(p.anim);
        // No jump: at most the route speed times a frame (plus rounding).
        if (f > 0) CHECK(glm::length(p.position - last) <= 1.0 / scene.fps + 1e-9);
        last = p.position;
      }
    }
    CHECK(min_distance >= keep - 1e-9);
    CHECK(guard_rooms.size() >= 3);  // entrance, renaissance, modern: through doors
    CHECK(guard_anims.count("walk") == 1);
    // Between frames too: the tracks themselves, sampled ten times a frame.
    const synmov::PlanRouter router(scene, synmov::kPlacedPersonRadius);
    const std::vector<synmov::PersonTrack> tracks = synmov::person_tracks(scene, router);
    for (const synmov::PersonTrack& tr : tracks)
      for (int k = 0; k <= 30000; ++k) {
        const glm::dvec2 p = synmov::track_pose(tr, k / (10.0 * scene.fps)).position;
        REQUIRE(wall_distance(scene, layout, p) >= keep - 1e-9);
        REQUIRE(router.clearance(p) >= synmov::kPlacedPersonRadius - 1e-9);  // pedestals too
      }
  }

  TEST_CASE(
      "a placed person with a velocity walks straight until the wall would be too close, "
      "then stands") {
    const Scene s = synmov::parse_scene(
        one_room_scene(R"({"id": "p", "at": [2, 6], "velocity": [1, 0]})"), "v.json");
    synmov::WorldOptions wo;
    wo.texel_size = 0;
    wo.bake_cache = "";
    synmov::World world(s, wo);
    // Before the wall: exactly at + velocity t, the file's heading, walking.
    const synmov::FrameContent early = world.people_at(50);
    REQUIRE(early.people.size() == 1);
    CHECK(early.people[0].position.x == doctest::Approx(4.0).epsilon(1e-12));
    CHECK(early.people[0].position.y == 6.0);
    CHECK(early.people[0].velocity.x == 1.0);
    CHECK(early.people[0].anim == "walk");
    // The wall face is at x = 9.9: the person stops 0.25 m before it and stands for good.
    const double stop = 10.0 - 0.1 - synmov::kPlacedPersonRadius;
    for (int f : {300, 1000}) {
      const synmov::FrameContent late = world.people_at(f);
      CHECK(late.people[0].position.x <= stop + 1e-12);
      CHECK(late.people[0].position.x >= stop - 1e-6);
      CHECK(late.people[0].velocity == glm::dvec2(0.0));
      CHECK(late.people[0].anim == "idle");
    }
  }

  TEST_CASE("a route walks around a pedestal at its speed; once stands at its last waypoint") {
    const Scene s = synmov::parse_scene(
        one_room_scene(
            R"({"id": "p", "at": [2, 4], "route": [[8, 4]], "speed": 1.5, "repeat": "once"})"),
        "r.json");
    const synmov::PlanRouter router(s, synmov::kPlacedPersonRadius);
    const auto tracks = synmov::person_tracks(s, router);
    REQUIRE(tracks.size() == 1);
    // The pedestal [4.5, 5.5]^2 blocks the straight line: the route bends around it.
    CHECK(tracks[0].points.size() > 2);
    CHECK(tracks[0].length() > 6.0);
    for (double t = 0; t < 10; t += 0.01) {
      const synmov::TrackPose pose = synmov::track_pose(tracks[0], t);
      CHECK(router.clearance(pose.position) >= synmov::kPlacedPersonRadius - 1e-9);
    }
    const synmov::TrackPose end = synmov::track_pose(tracks[0], 100.0);
    CHECK(end.position == glm::dvec2(8, 4));
    CHECK(end.velocity == glm::dvec2(0.0));
    const synmov::TrackPose mid = synmov::track_pose(tracks[0], 1.0);
    CHECK(glm::length(mid.velocity) == doctest::Approx(1.5));
    // back_and_forth comes back to the start after twice the length.
    synmov::PersonTrack bf = tracks[0];
    bf.repeat = synmov::RouteRepeat::BackAndForth;
    const double period = 2.0 * bf.length() / bf.speed;
    CHECK(glm::length(synmov::track_pose(bf, period).position - glm::dvec2(2, 4)) < 1e-9);
    CHECK(glm::length(synmov::track_pose(bf, 0.5 * period).position - glm::dvec2(8, 4)) < 1e-9);
  }

  TEST_CASE("routes that cannot be walked are refused naming the file, the person and the field") {
    const auto expect = [](const std::string& person, const std::string& path,
                           const std::string& words) {
      const std::string e = error_of(one_room_scene(person));
      CAPTURE(e);
      CHECK(e.find("routes.json") != std::string::npos);
      CHECK(e.find(path) != std::string::npos);
      CHECK(e.find(words) != std::string::npos);
    };
    expect(R"({"id": "g", "at": [2, 4], "route": [[40, 4]]})", "/people/0/route/0",
           "person 'g': waypoint (40, 4) is outside every room");
    expect(R"({"id": "g", "at": [2, 4], "route": [[3, 3], [9.95, 4]]})", "/people/0/route/1",
           "closer than 0.25 m");
    expect(R"({"id": "g", "at": [2, 4], "route": [[5, 4]]})", "/people/0/route/0",
           "closer than 0.25 m");  // inside the pedestal
    expect(R"({"id": "g", "at": [2, 4], "route": [[3, 3], [25, 4]]})", "/people/0/route/1",
           "person 'g': no way from (3, 3) to (25, 4)");
    expect(R"({"id": "g", "at": [2, 4], "velocity": [1, 0], "route": [[3, 3]]})", "/people/0/route",
           "either a velocity or a route");
    expect(R"({"id": "g", "at": [2, 4], "route": []})", "/people/0/route", "at least one");
    expect(R"({"id": "g", "at": [2, 4], "route": [[3, 3]], "speed": 0})", "/people/0/speed", "");
    expect(R"({"id": "g", "at": [2, 4], "route": [[3, 3]], "repeat": "twice"})", "/people/0/repeat",
           "unknown repeat 'twice'");
    expect(R"({"id": "g", "at": [2, 4], "speed": 2})", "/people/0/speed", "belong to a route");
    // NaN cannot be written in JSON: a scene built in code is checked when its World is made.
    Scene s = synmov::parse_scene(one_room_scene(R"({"id": "g", "at": [2, 4]})"), "routes.json");
    s.people[0].route = {{2.0, NAN}};
    try {
      synmov::World w(s);
      FAIL("a NaN waypoint was accepted");
    } catch (const synmov::Error& e) {
      const std::string m = e.what();
      CHECK(m.find("routes.json") != std::string::npos);
      CHECK(m.find("/people/0/route/0") != std::string::npos);
      CHECK(m.find("not finite") != std::string::npos);
    }
  }
}

namespace {

synmov::WorldOptions no_bake() {
  synmov::WorldOptions wo;
  wo.texel_size = 0;
  wo.bake_cache = "";
  return wo;
}

const synmov::PersonState* person(const synmov::FrameContent& c, std::uint16_t id) {
  for (const synmov::PersonState& p : c.people)
    if (p.id == id) return &p;
  return nullptr;
}

// Person `id` at `frame` (present: the test fails otherwise), by value.
synmov::PersonState person_at(synmov::World& w, int frame, std::uint16_t id) {
  const synmov::FrameContent c = w.people_at(frame);
  const synmov::PersonState* p = person(c, id);
  REQUIRE(p != nullptr);
  return *p;
}

std::string command_error(synmov::World& w, const synmov::PersonCommand& c) {
  try {
    w.command_person(c);
  } catch (const synmov::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_SUITE("world") {
  TEST_CASE(
      "a driven visitor sent to a goal two rooms away arrives, never within its radius of "
      "a wall") {
    const Scene scene = synmov::builtin_museum();
    const synmov::PlanLayout layout = synmov::plan_layout(scene);
    synmov::World world(scene, no_bake());
    if (!world.visitor_groups_simulated()) return;  // a build without crowd/: no visitors
    world.people_at(100);                           // the family is in (4 s)
    synmov::PersonCommand c;
    c.id = 1;
    c.target = {-2.5, 13.0};  // egypt: through entrance_modern and modern_egypt
    c.head_yaw = 0.4;
    world.command_person(c);
    CHECK(world.driven_people().empty());  // from the next frame on
    world.people_at(101);
    CHECK(world.driven_people() == std::vector<std::uint16_t>{1});
    double closest = INFINITY, best = INFINITY;
    std::set<int> rooms;
    for (int f = 101; f <= 1000; ++f) {
      const synmov::FrameContent content = world.people_at(f);
      const synmov::PersonState* p = person(content, 1);
      REQUIRE(p != nullptr);
      const double wd = wall_distance(scene, layout, p->position);
      closest = std::min(closest, wd);
      best = std::min(best, glm::length(p->position - c.target));
      rooms.insert(room_of(scene, p->position));
    }
    CHECK(closest >= synmov::kPlacedPersonRadius);
    CHECK(best < 0.3);
    CHECK(rooms.count(2) == 1);                                      // through modern
    CHECK(room_of(scene, person_at(world, 1000, 1).position) == 3);  // in egypt
  }

  TEST_CASE("a velocity into a wall stops at the wall; release gives the person back") {
    const Scene scene = synmov::builtin_museum();
    synmov::World world(scene, no_bake());
    const std::uint16_t visitor_a = std::uint16_t(scene.placed_person_id(1));  // at (12, 1)
    world.people_at(10);
    synmov::PersonCommand c;
    c.id = visitor_a;
    c.kind = synmov::PersonCommand::Kind::Velocity;
    c.target = {0.0, -1.0};  // the renaissance room's wall at y = -2 (face at -1.9)
    world.command_person(c);
    const double stop = -2.0 + 0.1 + synmov::kPlacedPersonRadius;
    double lowest = INFINITY;
    for (int f = 11; f <= 150; ++f)
      lowest = std::min(lowest, person_at(world, f, visitor_a).position.y);
    const synmov::PersonState end = person_at(world, 150, visitor_a);
    CHECK(lowest >= stop);
    CHECK(end.position.y < stop + 0.01);
    CHECK(end.position.x == doctest::Approx(12.0));
    CHECK(glm::length(end.velocity) < 1e-9);
    // Released: it walks back to where it left its placement and stands there again.
    c.kind = synmov::PersonCommand::Kind::Release;
    world.command_person(c);
    CHECK(world.driven_people().size() == 1);  // until the next frame
    world.people_at(151);
    CHECK(world.driven_people().empty());
    const synmov::PersonState back = person_at(world, 300, visitor_a);
    CHECK(glm::length(back.position - glm::dvec2(12, 1)) < 1e-9);
    CHECK(back.velocity == glm::dvec2(0.0));
    CHECK(back.heading == scene.people[1].heading);
  }

  TEST_CASE("a released placed person resumes its route where it left it") {
    const Scene scene = museum_placed_only();
    synmov::World world(scene, no_bake());
    const std::uint16_t guard = std::uint16_t(scene.placed_person_id(0));
    const synmov::PlanRouter router(scene, synmov::kPlacedPersonRadius);
    const synmov::PersonTrack track = synmov::person_tracks(scene, router)[0];
    const glm::dvec2 left = person_at(world, 50, guard).position;
    synmov::PersonCommand c;
    c.id = guard;
    c.target = {2.0, 6.5};
    world.command_person(c);
    const glm::dvec2 there = person_at(world, 200, guard).position;
    CHECK(glm::length(there - c.target) < 1e-9);
    c.kind = synmov::PersonCommand::Kind::Release;
    world.command_person(c);
    // Back at the point it left by frame 400, then on its route running late by the time away.
    bool passed = false;
    for (int f = 201; f <= 400 && !passed; ++f)
      passed = glm::length(person_at(world, f, guard).position - left) < 1e-9;
    CHECK(passed);
    const int back_at = world.people_frame();
    for (int k = 1; k <= 100; ++k) {
      const synmov::PersonState q = person_at(world, back_at + k, guard);
      const synmov::PersonState* p = &q;
      const synmov::TrackPose pose = synmov::track_pose(track, (50 + k) / scene.fps);
      CHECK(glm::length(p->position - pose.position) < 1e-6);
    }
  }

  TEST_CASE("bad person commands give errors naming the field") {
    synmov::World world(synmov::builtin_museum(), no_bake());
    if (!world.visitor_groups_simulated()) return;  // a build without crowd/: no visitors
    world.people_at(10);
    using K = synmov::PersonCommand::Kind;
    const auto err = [&](std::uint16_t id, K kind, glm::dvec2 target, const char* field,
                         std::optional<double> head_yaw = std::nullopt) {
      synmov::PersonCommand c;
      c.id = id;
      c.kind = kind;
      c.target = target;
      c.head_yaw = head_yaw;
      const std::string e = command_error(world, c);
      CAPTURE(e);
      CHECK(e.find(std::string(": ") + field + ": ") != std::string::npos);
      return e;
    };
    CHECK(err(0, K::Goal, {3, 3}, "id").find("no person has id 0") != std::string::npos);
    err(999, K::Goal, {3, 3}, "id");
    CHECK(err(15, K::Goal, {3, 3}, "id").find("not present") != std::string::npos);  // tourist
    err(16, K::Goal, {NAN, 3}, "target");
    CHECK(err(16, K::Goal, {40, 3}, "target").find("off the floor plan") != std::string::npos);
    err(16, K::Goal, {5, 4}, "target");  // the welcome statue
    CHECK(err(16, K::Velocity, {20, 0}, "target").find("above") != std::string::npos);
    err(16, K::Velocity, {1, 0}, "head_yaw", NAN);
    err(16, K::Velocity, {1, 0}, "head_yaw", 100.0);
    CHECK(world.driven_people().empty());
  }

  TEST_CASE("two Worlds given the same commands at the same frames give the same people") {
    if (!synmov::World(synmov::builtin_museum(), no_bake()).visitor_groups_simulated()) return;
    const auto run = [](std::vector<synmov::FrameContent>& out) {
      synmov::World w(synmov::builtin_museum(), no_bake());
      for (int f = 0; f <= 200; ++f) {
        out.push_back(w.people_at(f));
        synmov::PersonCommand c;
        if (f == 80) {
          c.id = 2;
          c.kind = synmov::PersonCommand::Kind::Velocity;
          c.target = {1.0, 0.5};
          c.torso_yaw = 0.3;
          w.command_person(c);
          c = synmov::PersonCommand{};
          c.id = 16;
          c.target = {8, 6};
          w.command_person(c);
        }
        if (f == 150) {
          c.id = 2;
          c.kind = synmov::PersonCommand::Kind::Release;
          w.command_person(c);
        }
      }
      // Asked again from the start: the logged commands are replayed.
      out.push_back(w.people_at(120));
    };
    std::vector<synmov::FrameContent> a, b;
    run(a);
    run(b);
    REQUIRE(a.size() == b.size());
    bool differs_from_undriven = false;
    synmov::World plain(synmov::builtin_museum(), no_bake());
    for (std::size_t k = 0; k < a.size(); ++k) {
      CAPTURE(k);
      REQUIRE(a[k].people.size() == b[k].people.size());
      for (std::size_t i = 0; i < a[k].people.size(); ++i) {
        CHECK(a[k].people[i].position == b[k].people[i].position);
        CHECK(a[k].people[i].velocity == b[k].people[i].velocity);
        CHECK(a[k].people[i].heading == b[k].people[i].heading);
      }
      REQUIRE(a[k].dynamic.size() == b[k].dynamic.size());
      for (std::size_t m = 0; m < a[k].dynamic.size(); ++m)
        CHECK(a[k].dynamic[m].positions == b[k].dynamic[m].positions);
    }
    const synmov::FrameContent undriven = plain.people_at(120);
    for (std::size_t i = 0; i < undriven.people.size(); ++i)
      differs_from_undriven =
          differs_from_undriven || undriven.people[i].position != a[120].people[i].position;
    CHECK(differs_from_undriven);
    CHECK(a.back().people.size() == a[120].people.size());
    for (std::size_t i = 0; i < a[120].people.size(); ++i)
      CHECK(a.back().people[i].position == a[120].people[i].position);
  }
}
