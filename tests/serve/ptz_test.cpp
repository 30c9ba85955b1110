// PTZ cameras: the scene file's "ptz" section and World's pose integration (world/src/ptz.cpp).
#include <doctest/doctest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include <synmov/world.h>

namespace {

constexpr double kPi = 3.14159265358979323846;

// The built-in museum with `ptz` added to camera 0, parsed as a file would be.
synmov::Scene museum_with_ptz(const nlohmann::json& ptz) {
  nlohmann::json j = nlohmann::json::parse(synmov::builtin_museum_json());
  j["cameras"][0]["ptz"] = ptz;
  return synmov::parse_scene(j.dump(), "ptz_scene.json");
}

std::string parse_error(const nlohmann::json& ptz) {
  try {
    museum_with_ptz(ptz);
  } catch (const synmov::Error& e) {
    return e.what();
  }
  return "";
}

const nlohmann::json kPtz = {{"pan_deg", {-90, 90}}, {"tilt_deg", {-30, 20}}, {"zoom", {1, 4}},
                             {"pan_speed_deg", 50},  {"tilt_speed_deg", 25},  {"zoom_speed", 1}};

}  // namespace

TEST_SUITE("serve") {
  TEST_CASE("a camera's ptz section is read in radians with its key-frames") {
    nlohmann::json p = kPtz;
    p["script"] = {{{"frame", 10}, {"pan_deg", 45}}, {{"frame", 20}, {"zoom", 2}}};
    const synmov::Scene s = museum_with_ptz(p);
    REQUIRE(s.cameras[0].ptz.has_value());
    const synmov::PtzSpec& z = *s.cameras[0].ptz;
    CHECK(z.pan[0] == doctest::Approx(-kPi / 2));
    CHECK(z.tilt[1] == doctest::Approx(20 * kPi / 180));
    CHECK(z.pan_speed == doctest::Approx(50 * kPi / 180));
    REQUIRE(z.script.size() == 2);
    CHECK(z.script[0].frame == 10);
    CHECK(*z.script[0].pan == doctest::Approx(kPi / 4));
    CHECK(!z.script[0].zoom);
    CHECK(!s.cameras[1].ptz.has_value());
  }

  TEST_CASE("ptz errors name the file and the field") {
    nlohmann::json p = kPtz;
    p["zoom"] = {2, 4};  // home zoom 1 outside
    CHECK(parse_error(p).find("ptz_scene.json") != std::string::npos);
    CHECK(parse_error(p).find("/cameras/0/ptz/zoom") != std::string::npos);
    p = kPtz;
    p["tilt_deg"] = {10, -10};
    CHECK(parse_error(p).find("/cameras/0/ptz/tilt_deg") != std::string::npos);
    p = kPtz;
    p["script"] = {{{"frame", 5}, {"pan_deg", 10}}, {{"frame", 5}, {"pan_deg", 20}}};
    CHECK(parse_error(p).find("/cameras/0/ptz/script/1/frame") != std::string::npos);
    p = kPtz;
    p["script"] = {{{"frame", 5}, {"pan_deg", 100}}};  // past the limit of 90
    CHECK(parse_error(p).find("/cameras/0/ptz/script/0/pan_deg") != std::string::npos);
    p = kPtz;
    p["spin"] = 1;
    CHECK(parse_error(p).find("unknown key 'spin'") != std::string::npos);
  }

  TEST_CASE("a PTZ camera turns toward its target at its maximum speed and stops on it") {
    synmov::World world(museum_with_ptz(kPtz), {false, 1, true, 0.0, ""});
    const std::string id = world.scene().cameras[0].id;
    const double fps = world.scene().fps, step = 50 * kPi / 180 / fps;
    world.command_camera({id, 3, 0.5, std::nullopt, 2.0});
    CHECK(world.ptz_at(id, 2).pan == 0.0);  // before its frame
    CHECK(world.ptz_at(id, 3).pan == doctest::Approx(step));
    CHECK(world.ptz_at(id, 5).pan == doctest::Approx(3 * step));
    CHECK(world.ptz_at(id, 5).zoom == doctest::Approx(1.0 + 3.0 / fps));
    CHECK(world.ptz_at(id, 200).pan == 0.5);  // exactly on the target
    CHECK(world.ptz_at(id, 200).zoom == 2.0);
    // An order for an earlier frame is integrated in its place: same poses as if given first.
    world.command_camera({id, 1, std::nullopt, -0.1, std::nullopt});
    synmov::World other(museum_with_ptz(kPtz), {false, 1, true, 0.0, ""});
    other.command_camera({id, 1, std::nullopt, -0.1, std::nullopt});
    other.command_camera({id, 3, 0.5, std::nullopt, 2.0});
    for (int f : {0, 4, 17, 60}) {
      CHECK(world.ptz_at(id, f).tilt == other.ptz_at(id, f).tilt);
      CHECK(world.ptz_at(id, f).pan == other.ptz_at(id, f).pan);
    }
  }

  TEST_CASE("pan turns the optical axis about world z and zoom scales the focal lengths") {
    synmov::World world(museum_with_ptz(kPtz), {false, 1, true, 0.0, ""});
    const synmov::Camera home = world.scene().cameras[0];
    world.command_camera({home.id, 0, 0.3, std::nullopt, 3.0});
    const synmov::Camera c = world.camera_at(home.id, 1000);
    CHECK(glm::length(c.centre() - home.centre()) < 1e-9);  // turns about its centre
    // The optical axis is the third row of R (camera z in world coordinates).
    const glm::dvec3 a0(home.R[0][2], home.R[1][2], home.R[2][2]);
    const glm::dvec3 a1(c.R[0][2], c.R[1][2], c.R[2][2]);
    double turn = std::atan2(a1.y, a1.x) - std::atan2(a0.y, a0.x);
    if (turn > kPi) turn -= 2 * kPi;
    if (turn <= -kPi) turn += 2 * kPi;
    CHECK(turn == doctest::Approx(0.3).epsilon(1e-9));
    CHECK(a1.z == doctest::Approx(a0.z).epsilon(1e-12));  // pan keeps the elevation
    CHECK(c.fx == doctest::Approx(3.0 * home.fx));
    CHECK(c.cx == home.cx);
    // Tilt lifts the axis by its angle.
    world.command_camera({home.id, 1001, std::nullopt, 0.2, std::nullopt});
    const synmov::Camera t = world.camera_at(home.id, 2000);
    const glm::dvec3 a2(t.R[0][2], t.R[1][2], t.R[2][2]);
    CHECK(std::asin(a2.z) - std::asin(a0.z) == doctest::Approx(0.2).epsilon(1e-9));
  }

  TEST_CASE("command_camera refuses what the camera cannot do, naming it") {
    synmov::World world(museum_with_ptz(kPtz), {false, 1, true, 0.0, ""});
    const std::string id = world.scene().cameras[0].id;
    CHECK_THROWS_WITH_AS(world.command_camera({id, 0, 3.0, std::nullopt, std::nullopt}),
                         doctest::Contains("pan 3 is outside"), synmov::Error);
    CHECK_THROWS_WITH_AS(world.command_camera({world.scene().cameras[1].id, 0, 0.1, {}, {}}),
                         doctest::Contains("not a PTZ camera"), synmov::Error);
    CHECK_THROWS_WITH_AS(world.command_camera({"nope", 0, 0.1, {}, {}}),
                         doctest::Contains("no such camera"), synmov::Error);
    CHECK_THROWS_AS(world.command_camera({id, 0, std::nan(""), {}, {}}), synmov::Error);
    CHECK_THROWS_AS(world.command_camera({id, -1, 0.1, {}, {}}), synmov::Error);
  }
}
