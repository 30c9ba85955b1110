// Scene JSON loading and validation: every rejection names the JSON path and the problem.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>
#include <string>

#include "synmov/lib.h"

using json = nlohmann::json;

namespace {

// A small valid scene exercising every section: two rooms sharing part of a wall, a door
// between them and one to the outside, both exhibit kinds, both camera forms.
const char* const kBase = R"({
  "name": "base", "seed": 7,
  "floor_plan": {"wall_height": 3, "wall_thickness": 0.2,
    "rooms": [{"id": "a", "polygon": [[0, 0], [5, 0], [5, 4], [0, 4]]},
              {"id": "b", "polygon": [[5, -1], [9, -1], [9, 4], [5, 4]]}],
    "doors": [{"id": "d", "at": [5, 2], "width": 1, "height": 2.2},
              {"id": "front", "at": [2.5, 0], "width": 1.2}]},
  "exhibits": [{"id": "p", "kind": "pedestal", "room": "a", "at": [2, 2], "yaw": 0.3,
                "labels": ["x"]},
               {"id": "q", "kind": "painting", "room": "b", "at": [9, 1.5], "size": [1, 0.8]}],
  "lights": [{"id": "l", "position": [2, 2, 2.5], "intensity": [1, 0.5, 0.2],
              "attenuation": [1, 0, 0.1]}],
  "cameras": [{"id": "c", "width": 320, "height": 240, "K": [300, 300, 159.5, 119.5],
               "R": [[1, 0, 0], [0, 0, -1], [0, 1, 0]], "t": [-2, 2, -2], "near": 0.1},
              {"id": "c2", "position": [8.5, 3.5, 2.8], "look_at": [6, 1, 1], "hfov_deg": 70}],
  "groups": [{"id": "g", "size": 2, "tastes": {"x": 0.5}, "strategy": "planned",
              "entry_door": "front"}],
  "people": [{"id": "m", "at": [1, 1], "heading": 0.1, "velocity": [0.2, 0]}]
})";

json base() {
  return json::parse(kBase);
}

struct Rejection {
  std::string path, reason, what, file;
};

Rejection rejection(const std::string& text) {
  try {
    synmov::parse_scene(text, "test.json");
  } catch (const synmov::SceneError& e) {
    return {e.json_path(), e.reason(), e.what(), e.file()};
  }
  FAIL("scene accepted: " << text.substr(0, 200));
  return {};
}

Rejection with(const char* pointer, const json& value) {
  json j = base();
  j[json::json_pointer(pointer)] = value;
  return rejection(j.dump());
}

std::string with_value(const char* pointer, const json& value) {
  json j = base();
  j[json::json_pointer(pointer)] = value;
  return j.dump();
}

Rejection without(const char* pointer) {
  json j = base();
  const json::json_pointer p(pointer);
  j[p.parent_pointer()].erase(p.back());
  return rejection(j.dump());
}

#define CHECK_REJECTED(rej, expected_path, words)                       \
  do {                                                                  \
    const Rejection r_ = (rej);                                         \
    CHECK_MESSAGE(r_.path == (expected_path), r_.what);                 \
    CHECK_MESSAGE(r_.reason.find(words) != std::string::npos, r_.what); \
    CHECK(r_.file == "test.json");                                      \
    CHECK(r_.what.rfind("test.json: ", 0) == 0);                        \
  } while (0)

std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST_SUITE("lib") {
  TEST_CASE("the base test scene is valid and keeps array order") {
    const synmov::Scene s = synmov::parse_scene(kBase, "test.json");
    CHECK(s.name == "base");
    CHECK(s.seed == 7);
    CHECK(s.source == "test.json");
    REQUIRE(s.plan.rooms.size() == 2);
    CHECK(s.plan.rooms[1].id == "b");
    CHECK(s.exhibits[1].kind == synmov::ExhibitKind::Painting);
    CHECK(s.groups[0].strategy == synmov::VisitStrategy::Planned);
    CHECK(s.groups[0].tastes.at("x") == 0.5);
    CHECK(s.lights[0].quadratic == doctest::Approx(0.1));
    CHECK(s.people[0].velocity.x == 0.2);
  }

  TEST_CASE("defaults apply where keys are left out") {
    const synmov::Scene s = synmov::parse_scene(
        R"({"floor_plan": {"rooms": [{"id": "r", "polygon": [[0,0],[4,0],[4,3],[0,3]]}]}})",
        "min.json");
    CHECK(s.name == "untitled");
    CHECK(s.seed == 1);
    CHECK(s.fps == 25.0);
    CHECK(s.plan.wall_height == 3.0);
    CHECK(s.plan.wall_thickness == 0.2);
    CHECK(s.cameras.empty());
    CHECK(s.plan.rooms[0].wall_albedo.x == doctest::Approx(0.8));
  }

  TEST_CASE("look-at cameras become K, R, t in the OpenCV frame") {
    const synmov::Scene s = synmov::parse_scene(kBase, "test.json");
    const synmov::Camera& c = s.cameras[1];
    CHECK(c.width == 640);  // default
    CHECK(c.cx == 319.5);
    CHECK(c.fx ==
          doctest::Approx(320.0 / std::tan(35.0 * std::numbers::pi / 180.0)).epsilon(1e-12));
    const glm::dvec3 centre = c.centre();
    CHECK(centre.x == doctest::Approx(8.5));
    CHECK(centre.z == doctest::Approx(2.8));
    // The look-at point projects to the principal point, in front of the camera.
    const glm::dvec3 p = c.to_camera({6, 1, 1});
    CHECK(p.z > 0);
    CHECK(std::fabs(p.x) < 1e-9);
    CHECK(std::fabs(p.y) < 1e-9);
    // World up (+z) maps to image up (-y).
    const glm::dvec3 up = c.R * glm::dvec3(0, 0, 1);
    CHECK(up.y < 0);
    CHECK(glm::determinant(c.R) == doctest::Approx(1.0));
  }

  TEST_CASE("JSON syntax errors report line and column") {
    CHECK_REJECTED(rejection("{\"floor_plan\": {\n  \"rooms\": [,]}}"), "", "line 2");
    CHECK_REJECTED(rejection("{"), "", "JSON syntax error");
    CHECK_REJECTED(rejection(""), "", "JSON syntax error");
    CHECK_REJECTED(rejection("{\"fps\": 1e999}"), "", "column");
  }

  TEST_CASE("unknown keys are rejected anywhere") {
    CHECK_REJECTED(with("/colour", 1), "/colour", "unknown key 'colour'");
    CHECK_REJECTED(with("/cameras/0/fov", 1), "/cameras/0/fov", "unknown key 'fov'");
    CHECK_REJECTED(with("/floor_plan/doors/0/swing", "in"), "/floor_plan/doors/0/swing",
                   "unknown key");
    CHECK_REJECTED(with("/floor_plan/rooms/1/a~0b", 1), "/floor_plan/rooms/1/a~0b", "unknown key");
  }

  TEST_CASE("duplicate JSON keys are rejected") {
    CHECK_REJECTED(rejection(R"({"fps": 25, "fps": 30, "floor_plan": {}})"), "/fps",
                   "duplicate key 'fps'");
  }

  TEST_CASE("wrong types name the expected type") {
    CHECK_REJECTED(with("/fps", "fast"), "/fps", "expected a number");
    CHECK_REJECTED(with("/floor_plan/rooms", json::object()), "/floor_plan/rooms",
                   "expected an array");
    CHECK_REJECTED(with("/exhibits/0/labels/0", 3), "/exhibits/0/labels/0", "expected a string");
    CHECK_REJECTED(with("/cameras/0/width", 320.5), "/cameras/0/width", "expected an integer");
    CHECK(synmov::parse_scene(
              std::string(kBase).replace(std::string(kBase).find("320"), 3, "320.0"), "test.json")
              .cameras[0]
              .width == 320);
    CHECK_REJECTED(with("/groups/0/size", true), "/groups/0/size", "expected an integer");
    CHECK_REJECTED(with("/floor_plan/rooms/0/polygon/1", json::array({5})),
                   "/floor_plan/rooms/0/polygon/1", "expected an array of 2 numbers");
    CHECK_REJECTED(with("/seed", -1), "/seed", "seed must be an integer");
    CHECK_REJECTED(rejection("[1, 2]"), "", "expected an object");
  }

  TEST_CASE("missing required keys are named") {
    CHECK_REJECTED(without("/floor_plan/rooms/0/id"), "/floor_plan/rooms/0",
                   "missing required key 'id'");
    CHECK_REJECTED(without("/floor_plan"), "", "missing required key 'floor_plan'");
    CHECK_REJECTED(without("/exhibits/0/kind"), "/exhibits/0", "missing required key 'kind'");
    CHECK_REJECTED(without("/cameras/0/R"), "/cameras/0", "missing required key 'R'");
    CHECK_REJECTED(without("/groups/0/entry_door"), "/groups/0", "'entry_door'");
    json j = base();
    j["cameras"][1].erase("position");
    j["cameras"][1].erase("look_at");
    j["cameras"][1].erase("hfov_deg");
    CHECK_REJECTED(rejection(j.dump()), "/cameras/1", "missing required key 'K'");
  }

  TEST_CASE("numbers out of range are rejected with the limit") {
    CHECK_REJECTED(with("/fps", -1), "/fps", "fps must be in [1, 1000] (got -1)");
    // A step of 1e300 s once threw people out of the world and aborted inside Embree.
    CHECK_REJECTED(with("/fps", 1e-300), "/fps",
                   "fps must be in [1, 1000] (got 1e-300): people are stepped once a frame, and "
                   "a step longer than 1 s walks them through walls");
    CHECK_REJECTED(with("/fps", 0.5), "/fps", "fps must be in [1, 1000]");
    CHECK_REJECTED(with("/fps", 1001), "/fps", "fps must be in [1, 1000]");
    CHECK_REJECTED(with("/exhibits/0/albedo", json::array({0.5, 1.5, 0.5})), "/exhibits/0/albedo/1",
                   "must be <= 1");
    CHECK_REJECTED(with("/floor_plan/rooms/0/polygon/1", json::array({1e5, 0})),
                   "/floor_plan/rooms/0/polygon/1/0", "must be <= 10000");
    CHECK_REJECTED(with("/floor_plan/wall_thickness", 0), "/floor_plan/wall_thickness",
                   "must be >= 0.01");
    CHECK_REJECTED(with("/lights/0/intensity/2", -0.5), "/lights/0/intensity/2", "must be >= 0");
    CHECK_REJECTED(with("/lights/0/attenuation", json::array({0, 0, 0})), "/lights/0/attenuation",
                   "all zero");
  }

  TEST_CASE("non-finite values in scenes built in code are rejected") {
    synmov::Scene s = synmov::parse_scene(kBase, "test.json");
    synmov::Scene bad = s;
    bad.plan.rooms[0].polygon[1].x = NAN;
    try {
      synmov::build_static_geometry(bad);
      FAIL("accepted a NaN vertex");
    } catch (const synmov::SceneError& e) {
      CHECK(e.json_path() == "/floor_plan/rooms/0/polygon/1");
      CHECK(e.reason().find("not finite") != std::string::npos);
    }
    bad = s;
    bad.cameras[0].fx = INFINITY;
    CHECK_THROWS_AS(synmov::build_static_geometry(bad), synmov::SceneError);
    bad = s;
    bad.exhibits[0].height = NAN;
    CHECK_THROWS_AS(synmov::build_static_geometry(bad), synmov::SceneError);
    bad = s;
    bad.plan.rooms[1].wall_albedo.y = NAN;
    try {
      synmov::build_static_geometry(bad);
      FAIL("accepted a NaN albedo");
    } catch (const synmov::SceneError& e) {
      CHECK(e.json_path() == "/floor_plan/rooms/1/wall_albedo");
    }
  }

  TEST_CASE("duplicate ids are rejected") {
    CHECK_REJECTED(with("/exhibits/1/id", "p"), "/exhibits/1/id", "duplicate id 'p'");
    CHECK_REJECTED(with("/floor_plan/rooms/1/id", "a"), "/floor_plan/rooms/1/id", "duplicate id");
    CHECK_REJECTED(with("/cameras/1/id", "c"), "/cameras/1/id", "duplicate id");
    CHECK_REJECTED(with("/floor_plan/doors/1/id", "d"), "/floor_plan/doors/1/id", "duplicate id");
    CHECK_REJECTED(with("/exhibits/0/id", "has/slash"), "/exhibits/0/id", "may only contain");
  }

  TEST_CASE("ids that would name a folder outside the output are refused") {
    // Camera ids become folders under --out: ".." once wrote a render into the folder above.
    const Rejection dotdot = with("/cameras/0/id", "..");
    CHECK(dotdot.what ==
          "test.json: /cameras/0/id: id '..' must not start with '.' (ids become file and folder "
          "names)");
    CHECK_REJECTED(with("/cameras/0/id", "."), "/cameras/0/id", "id '.' must not start with '.'");
    CHECK_REJECTED(with("/cameras/1/id", ".hidden"), "/cameras/1/id", "must not start with '.'");
    CHECK_REJECTED(with("/cameras/0/id", "a/b"), "/cameras/0/id",
                   "id 'a/b' may only contain letters, digits, '_', '-' and '.'");
    CHECK_REJECTED(with("/cameras/0/id", "a\\b"), "/cameras/0/id", "may only contain");
    CHECK_REJECTED(with("/cameras/0/id", std::string("a\0b", 3)), "/cameras/0/id",
                   "id 'a\\x00b' may only contain");
    CHECK_REJECTED(with("/cameras/0/id", "\x1b[31m"), "/cameras/0/id", "id '\\x1b[31m' may");
    CHECK_REJECTED(with("/cameras/0/id", ""), "/cameras/0/id", "id must not be empty");
    CHECK_REJECTED(with("/groups/0/id", ".."), "/groups/0/id", "must not start with '.'");
    CHECK(synmov::id_problem("cam_1.left-2") == "");
    CHECK(synmov::id_problem("..") != "");
    CHECK(synmov::id_problem(std::string(65, 'a')) == "id is 65 bytes; the limit is 64");
    // Scenes built in code meet the same rule in the validator.
    synmov::Scene s = synmov::parse_scene(kBase, "test.json");
    s.cameras[0].id = "..";
    try {
      synmov::build_static_geometry(s);
      FAIL("accepted camera id '..'");
    } catch (const synmov::SceneError& e) {
      CHECK(e.json_path() == "/cameras/0/id");
      CHECK(e.reason() == "id '..' must not start with '.' (ids become file and folder names)");
    }
  }

  TEST_CASE("more people than 16-bit instance ids can name are refused") {
    // Groups' visitors take ids 1.., placed people the next ones; 65535 is the last id.
    json j = base();
    j["groups"] = json::array();
    for (int i = 0; i < 66; ++i)
      j["groups"].push_back(
          {{"id", "g" + std::to_string(i)}, {"size", 1000}, {"entry_door", "front"}});
    const Rejection over = rejection(j.dump());
    CHECK(over.path == "/groups/65/size");
    CHECK(over.reason ==
          "the scene has more than 65535 people (group sizes plus placed people): instance ids "
          "are 16 bit");
    // 65 groups of 1000 and one of 534 leave exactly one id: the placed person takes it.
    j["groups"][65]["size"] = 534;
    CHECK_NOTHROW(synmov::parse_scene(j.dump(), "test.json"));
    j["groups"][65]["size"] = 535;
    const Rejection placed = rejection(j.dump());
    CHECK(placed.path == "/people/0");
    CHECK(placed.reason.find("more than 65535 people") != std::string::npos);
  }

  TEST_CASE("a UTF-8 byte order mark before the scene is skipped") {
    // RFC 8259 section 8.1 lets a parser ignore a leading BOM; editors on Windows write one.
    const synmov::Scene plain = synmov::parse_scene(kBase, "test.json");
    const synmov::Scene bom = synmov::parse_scene(std::string("\xef\xbb\xbf") + kBase, "test.json");
    CHECK(bom.cameras.size() == plain.cameras.size());
    CHECK(bom.name == plain.name);
    // Anywhere else it is not JSON.
    CHECK_REJECTED(rejection(std::string(" \xef\xbb\xbf") + kBase), "", "JSON syntax error");
  }

  TEST_CASE("sizes below a millimetre and fields of view below 0.1 degrees are refused") {
    // 1e-300 m exhibits once broke the geometry builder's face-orientation invariant.
    CHECK_REJECTED(with("/exhibits/0/size", json::array({1e-300, 1e-300})), "/exhibits/0/size/0",
                   "must be >= 0.001 (got 1e-300)");
    CHECK_REJECTED(with("/exhibits/1/height", 1e-300), "/exhibits/1/height", "must be >= 0.001");
    CHECK_REJECTED(with("/floor_plan/doors/0/width", 1e-300), "/floor_plan/doors/0/width",
                   "must be >= 0.001");
    CHECK_REJECTED(with("/floor_plan/wall_height", 1e-300), "/floor_plan/wall_height",
                   "must be >= 0.001");
    // fx = (w / 2) / tan(hfov / 2) overflowed to +inf and was reported at /K/0.
    CHECK_REJECTED(with("/cameras/1/hfov_deg", 1e-300), "/cameras/1/hfov_deg",
                   "hfov_deg must be in [0.1, 170] (got 1e-300)");
    synmov::Scene s = synmov::parse_scene(kBase, "test.json");
    s.exhibits[0].size = {1e-300, 1e-300};
    CHECK_THROWS_WITH_AS(synmov::build_static_geometry(s), doctest::Contains("/exhibits/0/size"),
                         synmov::SceneError);
  }

  TEST_CASE("a light inside a wall is refused") {
    // x = 5 is the wall the two rooms share; 0.05 m off its centre line is inside the 0.2 m wall.
    CHECK_REJECTED(with("/lights/0/position", json::array({4.95, 2, 2})), "/lights/0/position",
                   "light 'l' at (4.95, 2, 2) is inside a wall (closer than half the wall "
                   "thickness to a wall centre line)");
    CHECK_NOTHROW(synmov::parse_scene(with_value("/lights/0/position", json::array({4.8, 2, 2})),
                                      "test.json"));
  }

  TEST_CASE("a group whose tastes name no exhibit is refused; empty tastes like every one") {
    CHECK_REJECTED(with("/groups/0/tastes", json{{"opera", 1.0}}), "/groups/0/tastes",
                   "group 'g' likes no exhibit: no exhibit has a label among its tastes (opera) "
                   "with a weight > 0");
    CHECK_REJECTED(with("/groups/0/tastes", json{{"x", 0.0}}), "/groups/0/tastes", "likes no");
    CHECK_NOTHROW(synmov::parse_scene(with_value("/groups/0/tastes", json::object()), "test.json"));
  }

  TEST_CASE("room outlines must be simple polygons with area") {
    const char* poly = "/floor_plan/rooms/0/polygon";
    CHECK_REJECTED(with(poly, json::parse("[[0,0],[5,0]]")), poly, "at least 3");
    CHECK_REJECTED(with(poly, json::parse("[[0,0],[2,0],[5,0]]")), poly, "zero area");
    CHECK_REJECTED(with(poly, json::parse("[[0,0],[5,0],[1,4],[4,4]]")),
                   "/floor_plan/rooms/0/polygon/3", "self-intersecting");
    CHECK_REJECTED(with(poly, json::parse("[[0,0],[5,0],[5,0],[5,4],[0,4]]")),
                   "/floor_plan/rooms/0/polygon/2", "zero-length edge");
    CHECK_REJECTED(with(poly, json::parse("[[0,0],[5,0],[5,4],[5,2],[0,4]]")),
                   "/floor_plan/rooms/0/polygon/2", "fold back");
  }

  TEST_CASE("clockwise room outlines are turned counter-clockwise") {
    json j = base();
    j["floor_plan"]["rooms"][0]["polygon"] = json::parse("[[0,0],[0,4],[5,4],[5,0]]");
    const synmov::Scene s = synmov::parse_scene(j.dump(), "test.json");
    const auto& p = s.plan.rooms[0].polygon;
    REQUIRE(p.size() == 4);
    double twice = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      twice += p[i].x * p[(i + 1) % 4].y - p[(i + 1) % 4].x * p[i].y;
    CHECK(twice == doctest::Approx(40.0));
  }

  TEST_CASE("overlapping rooms are rejected") {
    const Rejection r =
        with("/floor_plan/rooms/1/polygon", json::parse("[[4,-1],[9,-1],[9,4],[4,4]]"));
    CHECK(r.path.rfind("/floor_plan/rooms/", 0) == 0);
    CHECK_MESSAGE(r.reason.find("overlap") != std::string::npos, r.what);
  }

  TEST_CASE("doors must sit on a wall, fit it and be lower than it") {
    CHECK_REJECTED(with("/floor_plan/doors/0/at", json::array({3, 2})), "/floor_plan/doors/0/at",
                   "not on any wall");
    CHECK_REJECTED(with("/floor_plan/doors/0/width", 3.9), "/floor_plan/doors/0/width",
                   "does not fit");
    CHECK_REJECTED(with("/floor_plan/doors/0/height", 3.5), "/floor_plan/doors/0/height", "taller");
    CHECK_REJECTED(with("/floor_plan/doors/2", json::parse(R"({"id": "d2", "at": [5, 2.5]})")),
                   "/floor_plan/doors/2/at", "overlaps door 'd'");
    // A third room whose corner (2, 4) lies on room a's top wall: a door across it is refused.
    json j = base();
    j["floor_plan"]["rooms"].push_back(
        json::parse(R"({"id": "c", "polygon": [[2,4],[5,4],[5,7],[2,7]]})"));
    j["floor_plan"]["doors"].push_back(json::parse(R"({"id": "x", "at": [2.2, 4], "width": 0.6})"));
    CHECK_REJECTED(rejection(j.dump()), "/floor_plan/doors/2/width", "wall junction");
  }

  TEST_CASE("exhibits must stand inside their room, clear of walls and doors") {
    CHECK_REJECTED(with("/exhibits/0/at", json::array({7, 2})), "/exhibits/0/at",
                   "outside its room");
    CHECK_REJECTED(with("/exhibits/0/at", json::array({0.38, 2})), "/exhibits/0/at",
                   "inside a wall");
    CHECK_REJECTED(with("/exhibits/0/at", json::array({2.5, 0.55})), "/exhibits/0/at",
                   "overlaps door 'front'");
    CHECK_REJECTED(with("/exhibits/0/room", "zz"), "/exhibits/0/room", "unknown room 'zz'");
    CHECK_REJECTED(with("/exhibits/0/kind", "statue"), "/exhibits/0/kind", "unknown exhibit kind");
    CHECK_REJECTED(with("/exhibits/0/height", 3.5), "/exhibits/0/height", "taller than the wall");
  }

  TEST_CASE("paintings must hang on a wall of their room") {
    CHECK_REJECTED(with("/exhibits/1/at", json::array({7, 2})), "/exhibits/1/at",
                   "not on a wall of its room");
    CHECK_REJECTED(with("/exhibits/1/at", json::array({0, 2})), "/exhibits/1/at",
                   "not on a wall of its room 'b'");
    CHECK_REJECTED(with("/exhibits/1/at", json::array({5, 2.2})), "/exhibits/1/at",
                   "overlaps door 'd'");
    CHECK_REJECTED(with("/exhibits/1/size", json::array({6, 0.8})), "/exhibits/1/size",
                   "does not fit");
    CHECK_REJECTED(with("/exhibits/1/height", 2.8), "/exhibits/1/height", "outside the wall");
    CHECK_REJECTED(with("/exhibits/1/yaw", 0.5), "/exhibits/1/yaw", "pedestals only");
  }

  TEST_CASE("camera intrinsics and extrinsics are checked") {
    CHECK_REJECTED(with("/cameras/0/K/0", 0), "/cameras/0/K/0", "fx must be > 0");
    CHECK_REJECTED(with("/cameras/0/K/1", -1), "/cameras/0/K/1", "fy must be > 0");
    CHECK_REJECTED(with("/cameras/0/width", 0), "/cameras/0/width", "must be >= 1");
    CHECK_REJECTED(with("/cameras/0/height", 8193), "/cameras/0/height", "must be <= 8192");
    CHECK_REJECTED(with("/cameras/0/R/0", json::array({1, 0.1, 0})), "/cameras/0/R",
                   "not orthonormal");
    CHECK_REJECTED(with("/cameras/0/R/0", json::array({-1, 0, 0})), "/cameras/0/R", "reflection");
    CHECK_REJECTED(with("/cameras/0/near", 0), "/cameras/0/near", "must be > 0");
    CHECK_REJECTED(with("/cameras/0/t", json::array({-20, 2, -2})), "/cameras/0",
                   "outside every room");
    CHECK_REJECTED(with("/cameras/0/t", json::array({-2, -1, -2})), "/cameras/0",
                   "below the floor");
    CHECK_REJECTED(with("/cameras/1/position", json::array({5.05, 3.5, 2.5})), "/cameras/1",
                   "inside a wall");
    CHECK_REJECTED(with("/cameras/1/look_at", json::array({8.5, 3.5, 0})), "/cameras/1/look_at",
                   "parallel to world up");
    CHECK_REJECTED(with("/cameras/1/hfov_deg", 180), "/cameras/1/hfov_deg", "[0.1, 170]");
    CHECK_REJECTED(with("/cameras/1/K", json::array({1, 1, 1, 1})), "/cameras/1/position", "mixes");
  }

  TEST_CASE("lights must be inside the building") {
    CHECK_REJECTED(with("/lights/0/position", json::array({2, 2, 3.5})), "/lights/0/position",
                   "outside the building");
    CHECK_REJECTED(with("/lights/0/position", json::array({20, 20, 1})), "/lights/0/position",
                   "outside the building");
  }

  TEST_CASE("visitor groups are checked") {
    CHECK_REJECTED(with("/groups/0/entry_door", "nope"), "/groups/0/entry_door",
                   "unknown entry_door 'nope'");
    CHECK_REJECTED(with("/groups/0/tastes/x", 1.5), "/groups/0/tastes/x", "must be <= 1");
    CHECK_REJECTED(with("/groups/0/tastes/x", -0.1), "/groups/0/tastes/x", "must be >= 0");
    CHECK_REJECTED(with("/groups/0/strategy", "random"), "/groups/0/strategy",
                   "unknown strategy 'random'");
    CHECK_REJECTED(with("/groups/0/speed", -1), "/groups/0/speed", "must be > 0");
    CHECK_REJECTED(with("/groups/0/size", -1), "/groups/0/size", "must be >= 1");
    CHECK_REJECTED(with("/groups/0/entry_time", -5), "/groups/0/entry_time", "must be >= 0");
    CHECK_REJECTED(with("/groups/0/time_budget", 0), "/groups/0/time_budget", "must be > 0");
  }

  TEST_CASE("people must stand inside a room, clear of walls") {
    CHECK_REJECTED(with("/people/0/at", json::array({20, 20})), "/people/0/at",
                   "outside every room");
    CHECK_REJECTED(with("/people/0/at", json::array({0.2, 1})), "/people/0/at", "closer than");
    CHECK_REJECTED(with("/people/0/velocity", json::array({9, 9})), "/people/0/velocity", "10 m/s");
  }

  TEST_CASE("input sizes are bounded") {
    json poly = json::array();
    for (int i = 0; i < 1025; ++i) {
      const double a = 2 * std::numbers::pi * i / 1025;
      poly.push_back({2 + std::cos(a), 2 + std::sin(a)});
    }
    CHECK_REJECTED(with("/floor_plan/rooms/0/polygon", poly), "/floor_plan/rooms/0/polygon",
                   "limit is 1024");
    json j = base();
    for (int i = 0; i < 4097; ++i) j["people"].push_back(j["people"][0]);
    CHECK_REJECTED(rejection(j.dump()), "/people", "limit is 4096");
    std::string deep = "{\"name\": ";
    for (int i = 0; i < 40; ++i) deep += "[";
    CHECK_REJECTED(rejection(deep),
                   "/name/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0",
                   "nesting deeper than 32");
    CHECK_REJECTED(rejection(std::string(17u << 20, ' ')), "", "limit is");
  }

  TEST_CASE("load_scene reports unreadable files as SceneError") {
    const std::filesystem::path missing = "/nonexistent-synmov/scene.json";
    try {
      synmov::load_scene(missing);
      FAIL("loaded a missing file");
    } catch (const synmov::SceneError& e) {
      CHECK(e.file() == missing.string());
      CHECK(e.json_path().empty());
      CHECK(e.reason().find("no such file") != std::string::npos);
    }
    try {
      synmov::load_scene(SYNMOV_SOURCE_DIR "/scenes");
      FAIL("loaded a folder");
    } catch (const synmov::SceneError& e) {
      CHECK(e.reason().find("not a regular file") != std::string::npos);
    }
  }

  TEST_CASE("the example in docs/scene-format.md is a valid scene") {
    const std::string doc = read_text(SYNMOV_SOURCE_DIR "/docs/scene-format.md");
    const auto start = doc.find("```json\n");
    REQUIRE(start != std::string::npos);
    const auto end = doc.find("```", start + 8);
    REQUIRE(end != std::string::npos);
    const synmov::Scene s = synmov::parse_scene(doc.substr(start + 8, end - start - 8), "doc");
    CHECK(s.plan.rooms.size() == 2);
    CHECK(s.cameras.size() == 2);
    CHECK(synmov::build_static_geometry(s).meshes.size() > 10);
  }

  TEST_CASE("the built-in museum is the embedded scenes/museum.json and is valid") {
    const std::string file = read_text(SYNMOV_SOURCE_DIR "/scenes/museum.json");
    CHECK(synmov::builtin_museum_json() == file);
    const synmov::Scene m = synmov::builtin_museum();
    const synmov::Scene f = synmov::load_scene(SYNMOV_SOURCE_DIR "/scenes/museum.json");
    CHECK(m.source == "<built-in museum>");
    CHECK(f.plan.rooms.size() == m.plan.rooms.size());
    CHECK(m.plan.rooms.size() >= 5);
    CHECK(m.plan.doors.size() >= m.plan.rooms.size());
    CHECK(m.exhibits.size() >= 10);
    int paintings = 0;
    std::map<std::string, int> labels;
    for (const auto& e : m.exhibits) {
      paintings += e.kind == synmov::ExhibitKind::Painting;
      for (const auto& l : e.labels) ++labels[l];
    }
    CHECK(paintings >= 3);
    CHECK(m.exhibits.size() - paintings >= 3);
    for (const char* l : {"sculpture", "renaissance", "modern", "egypt", "kids"})
      CHECK_MESSAGE(labels[l] > 0, l);
    CHECK(m.lights.size() == 6);
    CHECK(m.groups.size() >= 3);
    CHECK(m.groups.size() <= 4);
    CHECK(m.people.size() >= 2);
    CHECK(m.people.size() <= 4);
    // At least one room is not convex (the L-shaped gallery).
    bool concave = false;
    for (const auto& r : m.plan.rooms)
      for (std::size_t i = 0; i < r.polygon.size(); ++i) {
        const auto &a = r.polygon[i], &b = r.polygon[(i + 1) % r.polygon.size()],
                   &c = r.polygon[(i + 2) % r.polygon.size()];
        concave = concave || (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x) < 0;
      }
    CHECK(concave);
    // Four surveillance cameras high up, looking down into the rooms.
    REQUIRE(m.cameras.size() == 4);
    for (const auto& c : m.cameras) {
      CHECK(c.width == 640);
      CHECK(c.height == 480);
      CHECK(c.centre().z > 0.8 * m.plan.wall_height);
      const glm::dvec3 axis = glm::transpose(c.R) * glm::dvec3(0, 0, 1);  // optical axis, world
      CHECK(axis.z < -0.2);
    }
    // Lights of different colours.
    std::set<std::array<float, 3>> colours;
    for (const auto& l : m.lights) colours.insert({l.intensity.x, l.intensity.y, l.intensity.z});
    CHECK(colours.size() == m.lights.size());
  }
}
