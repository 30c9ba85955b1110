#include <doctest/doctest.h>

#include <cmath>
#include <set>

#include "synmov/characters.h"

using namespace synmov;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 1.0 / 25.0;  // seconds per frame at 25 fps

glm::dvec2 polar(double speed, double deg) {
  return {speed * std::cos(deg * kPi / 180), speed * std::sin(deg * kPi / 180)};
}

const CharacterModel& person() {
  static const CharacterModel m = build_procedural_person(draw_person_params(11, 2));
  return m;
}

/// Walks a velocity script (world velocity per frame, heading per frame) and reports foot
/// slide and the largest vertex jump between consecutive frames.
/// Swing feet move up to this many times the body's distance per frame (measured: 2.3 to 3.1
/// for steady walking, running, striding and walking backwards).
constexpr double kSwingFactor = 3.2;

struct ScriptResult {
  double slide_per_metre = 0, max_jump = 0, distance = 0, max_step_slide = 0;
  double max_excess = 0;  ///< largest jump - kSwingFactor * v * dt, metres
  int class_changes = 0;
};

template <class VelocityAt, class HeadingAt>
ScriptResult run_script(const CharacterModel& m, AnimatorConfig cfg, int frames, VelocityAt vel,
                        HeadingAt heading) {
  Animator a(m, cfg);
  CharacterInput in;
  in.velocity = vel(0);
  in.heading = heading(0);
  a.reset(in);
  FootSlideMeter meter;
  PersonPose prev = pose_person(m, a.state(), 1, cfg);
  meter.add(m, prev, 0.0);
  ScriptResult r;
  AnimClass last = a.state().anim;
  for (int i = 1; i <= frames; ++i) {
    const double v_before = glm::length(in.velocity);
    in.velocity = vel(i);
    in.heading = heading(i);
    in.position += glm::dvec3(in.velocity, 0.0) * kDt;
    a.step(in, kDt);
    const PersonPose pose = pose_person(m, a.state(), 1, cfg);
    meter.add(m, pose, glm::length(in.velocity) * kDt);
    const double jump = max_vertex_jump(prev, pose);
    r.max_jump = std::max(r.max_jump, jump);
    const double v = std::max(v_before, glm::length(in.velocity));
    r.max_excess = std::max(r.max_excess, jump - kSwingFactor * v * kDt);
    if (a.state().anim != last) ++r.class_changes;
    last = a.state().anim;
    prev = pose;
  }
  r.slide_per_metre = meter.slide_per_metre();
  r.distance = meter.distance();
  r.max_step_slide = meter.max_step_slide();
  return r;
}

}  // namespace

TEST_SUITE("characters") {
  TEST_CASE("class selection table: speed thresholds and direction sectors") {
    const ClassSelectionConfig cfg;
    struct Row {
      double speed, deg;
      AnimClass from, expect;
    };
    const Row rows[] = {
        {0.0, 0, AnimClass::Idle, AnimClass::Idle},
        {0.15, 0, AnimClass::Idle, AnimClass::Idle},  // below idle_to_walk
        {0.25, 0, AnimClass::Idle, AnimClass::Walk},
        {1.2, 0, AnimClass::Idle, AnimClass::Walk},
        {1.2, 30, AnimClass::Idle, AnimClass::Walk},
        {1.2, -30, AnimClass::Idle, AnimClass::Walk},
        {1.2, 90, AnimClass::Idle, AnimClass::StrideLeft},
        {1.2, 60, AnimClass::Idle, AnimClass::StrideLeft},
        {1.2, -90, AnimClass::Idle, AnimClass::StrideRight},
        {1.2, -120, AnimClass::Idle, AnimClass::StrideRight},
        {1.2, 180, AnimClass::Idle, AnimClass::WalkBack},
        {1.2, -150, AnimClass::Idle, AnimClass::WalkBack},
        {3.0, 0, AnimClass::Walk, AnimClass::Run},
        {3.0, 10, AnimClass::Idle, AnimClass::Run},
        {3.0, 90, AnimClass::Run, AnimClass::StrideLeft},  // no sideways run: stride
        {3.0, 180, AnimClass::Run, AnimClass::WalkBack},
        {0.05, 90, AnimClass::StrideLeft, AnimClass::Idle},
    };
    for (const Row& r : rows) {
      INFO("speed " << r.speed << " deg " << r.deg << " from " << anim_class_name(r.from));
      CHECK(select_class(polar(r.speed, r.deg), r.from, cfg) == r.expect);
    }
  }

  TEST_CASE("class selection has hysteresis at speed thresholds and sector edges") {
    const ClassSelectionConfig cfg;
    // Between walk_to_idle and idle_to_walk: keeps whichever it had.
    CHECK(select_class(polar(0.15, 0), AnimClass::Walk, cfg) == AnimClass::Walk);
    CHECK(select_class(polar(0.15, 0), AnimClass::Idle, cfg) == AnimClass::Idle);
    // Between run_to_walk and walk_to_run.
    CHECK(select_class(polar(2.0, 0), AnimClass::Run, cfg) == AnimClass::Run);
    CHECK(select_class(polar(2.0, 0), AnimClass::Walk, cfg) == AnimClass::Walk);
    CHECK(select_class(polar(1.85, 0), AnimClass::Run, cfg) == AnimClass::Walk);
    // Sector edge at 45 degrees, hysteresis 10 degrees.
    CHECK(select_class(polar(1.0, 50), AnimClass::Walk, cfg) == AnimClass::Walk);
    CHECK(select_class(polar(1.0, 50), AnimClass::StrideLeft, cfg) == AnimClass::StrideLeft);
    CHECK(select_class(polar(1.0, 40), AnimClass::StrideLeft, cfg) == AnimClass::StrideLeft);
    CHECK(select_class(polar(1.0, 56), AnimClass::Walk, cfg) == AnimClass::StrideLeft);
    CHECK(select_class(polar(1.0, 34), AnimClass::StrideLeft, cfg) == AnimClass::Walk);
    CHECK(select_class(polar(1.0, 140), AnimClass::StrideLeft, cfg) == AnimClass::StrideLeft);
    CHECK(select_class(polar(1.0, 140), AnimClass::WalkBack, cfg) == AnimClass::WalkBack);

    // A person whose speed wobbles around a threshold (and direction around a sector edge)
    // changes class at most once.
    const CharacterModel& m = person();
    for (const std::array<double, 4>& c :
         {std::array<double, 4>{2.1, 0, 0.08, 0}, std::array<double, 4>{0.15, 0, 0.04, 0},
          std::array<double, 4>{1.2, 45, 0, 6}}) {
      // Named variables, not a structured binding: the lambdas below capture them, which
      // C++20 allows for bindings but clang 14 does not implement (P1091R3, clang 16).
      const double speed = c[0], deg = c[1], wobble_speed = c[2], wobble_deg = c[3];
      const ScriptResult r = run_script(
          m, {}, 200,
          [&](int i) {
            return polar(speed + wobble_speed * std::sin(i * 0.9),
                         deg + wobble_deg * std::sin(i * 1.3));
          },
          [](int) { return 0.0; });
      INFO("speed " << speed << " deg " << deg);
      CHECK(r.class_changes <= 1);
    }
  }

  TEST_CASE("the phase advances with distance walked over the class cycle distance") {
    const CharacterModel& m = person();
    Animator a(m);
    CharacterInput in;
    in.velocity = {1.0, 0.0};
    a.reset(in);
    REQUIRE(a.state().anim == AnimClass::Walk);
    const double L = m.classes[int(AnimClass::Walk)].cycle_distance;
    double expect = 0;
    for (int i = 0; i < 10; ++i) {
      a.step(in, kDt);
      expect += 1.0 * kDt / L;
    }
    CHECK(a.state().phase == doctest::Approx(expect - std::floor(expect)));
    CHECK(a.state().distance == doctest::Approx(0.4));
  }

  TEST_CASE("feet do not slide: foot slide per metre walked stays below 2 cm") {
    const CharacterModel& m = person();
    struct Case {
      double speed, deg;
    };
    for (const Case c : {Case{1.2, 0}, Case{0.5, 0}, Case{1.9, 0}, Case{3.5, 0}, Case{1.0, 90},
                         Case{1.0, -90}, Case{0.9, 180}, Case{1.2, 30}, Case{1.0, 120}}) {
      const ScriptResult r = run_script(
          m, {}, 250, [&](int) { return polar(c.speed, c.deg); }, [](int) { return 0.3; });
      INFO("speed " << c.speed << " deg " << c.deg << ": slide " << r.slide_per_metre
                    << " m/m, worst frame " << r.max_step_slide);
      CHECK(r.distance > 0);
      CHECK(r.slide_per_metre < 0.02);
    }
    // Without legs alignment an off-axis walk slides (the metric can fail).
    AnimatorConfig no_align;
    no_align.align_legs_to_velocity = false;
    const ScriptResult off = run_script(
        m, no_align, 250, [&](int) { return polar(1.2, 35); }, [](int) { return 0.0; });
    CHECK(off.slide_per_metre > 0.1);
  }

  TEST_CASE("transitions are continuous: vertex jumps per frame stay within 3.2 v dt + 10 cm") {
    // Bound (docs/characters.md): at 25 fps, for speeds up to the run cap (4 m/s) and a velocity
    // that changes abruptly, no vertex moves more than kSwingFactor * v * dt + 10 cm between two
    // consecutive frames (v: the larger speed of the two frames). The first term is the swing
    // foot of the steady gaits; the 10 cm is the transition's share (a pose difference of up to
    // 0.6 m blended over 0.25 s). At the run cap that is 61 cm, at 1.2 m/s 25 cm.
    const CharacterModel& m = person();
    RandomStream rs(5, 1, 1);
    std::vector<glm::dvec2> script;
    for (int seg = 0; seg < 60; ++seg) {
      const double speed = rs.uniform(0.0, 4.0), deg = rs.uniform(-180.0, 180.0);
      const int len = 3 + int(rs.uniform(0.0, 20.0));
      for (int k = 0; k < len; ++k) script.push_back(polar(speed, deg));
    }
    auto vel = [&](int i) { return script[std::size_t(i) % script.size()]; };
    auto head = [](int i) { return 0.02 * i; };  // turning slowly
    const int frames = int(script.size());
    const ScriptResult smooth = run_script(m, {}, frames, vel, head);
    INFO("with transitions: max jump " << smooth.max_jump << " m, excess " << smooth.max_excess);
    CHECK(smooth.class_changes > 20);
    CHECK(smooth.max_excess < 0.10);
    // Steady walking at 1.2 m/s: the swing foot alone.
    const ScriptResult walk = run_script(
        m, {}, 100, [](int) { return polar(1.2, 0); }, head);
    CHECK(walk.max_jump < kSwingFactor * 1.2 * kDt);
    // Without the temporary key frame the switches jump much further (the bound can fail).
    AnimatorConfig abrupt;
    abrupt.transition_time = 0;
    abrupt.match_phase_on_transition = false;
    abrupt.max_legs_yaw_rate = 1e9;
    const ScriptResult hard = run_script(m, abrupt, frames, vel, head);
    INFO("without transitions: max jump " << hard.max_jump << " m, excess " << hard.max_excess);
    CHECK(hard.max_excess > 0.3);
  }

  TEST_CASE("look-at keeps both joints within their limits for any target, including behind") {
    const JointLimits tl = default_torso_limits(), hl = default_head_limits();
    RandomStream rs(3, 3, 3);
    const glm::dvec3 pos(1, 2, 0);
    for (int i = 0; i < 2000; ++i) {
      const double heading = rs.uniform(-kPi, kPi);
      const glm::dvec3 target =
          pos + glm::dvec3(rs.uniform(-10, 10), rs.uniform(-10, 10), rs.uniform(-5, 8));
      const JointRotations j = look_at(pos, heading, target, 1.6, tl, hl);
      CHECK(tl.contains(j.torso));
      CHECK(hl.contains(j.head));
    }
    // Straight behind: both joints at their yaw limit on one side, stable with `previous`.
    const glm::dvec3 behind = pos + glm::dvec3(-5, 0, 1.6);
    const JointRotations b = look_at(pos, 0.0, behind, 1.6, tl, hl);
    CHECK(ypr_from_quat(b.head).x == doctest::Approx(hl.yaw_max));
    CHECK(ypr_from_quat(b.torso).x == doctest::Approx(tl.yaw_max));
    JointRotations right;
    right.head = quat_from_ypr(-0.3, 0, 0);
    const JointRotations b2 = look_at(pos, 0.0, behind, 1.6, tl, hl, &right);
    CHECK(ypr_from_quat(b2.head).x == doctest::Approx(hl.yaw_min));
    CHECK(ypr_from_quat(b2.torso).x == doctest::Approx(tl.yaw_min));
    // Head first: a target 30 degrees left needs no torso turn; 100 degrees needs 30 of torso.
    const JointRotations l30 = look_at(pos, 0.0, pos + glm::dvec3(polar(4, 30), 1.6), 1.6, tl, hl);
    CHECK(ypr_from_quat(l30.head).x == doctest::Approx(kPi / 6));
    CHECK(rotation_angle_between(l30.torso, glm::quat(1, 0, 0, 0)) < 1e-6);
    const JointRotations l100 =
        look_at(pos, 0.0, pos + glm::dvec3(polar(4, 100), 1.6), 1.6, tl, hl);
    CHECK(ypr_from_quat(l100.head).x == doctest::Approx(hl.yaw_max));
    CHECK(ypr_from_quat(l100.torso).x == doctest::Approx(100 * kPi / 180 - hl.yaw_max));
  }

  TEST_CASE("the animator clamps client joint rotations and turns joints at bounded rates") {
    const CharacterModel& m = person();
    AnimatorConfig cfg;
    Animator a(m, cfg);
    CharacterInput in;
    a.reset(in);
    RandomStream rs(8, 8, 8);
    for (int i = 0; i < 200; ++i) {
      JointRotations j;
      j.torso = glm::normalize(glm::quat(float(rs.normal()), float(rs.normal()), float(rs.normal()),
                                         float(rs.normal())));
      j.head = glm::normalize(glm::quat(float(rs.normal()), float(rs.normal()), float(rs.normal()),
                                        float(rs.normal())));
      in.joints = j;
      const JointRotations before = a.state().joints;
      a.step(in, kDt);
      CHECK(cfg.torso_limits.contains(a.state().joints.torso));
      CHECK(cfg.head_limits.contains(a.state().joints.head));
      CHECK(rotation_angle_between(before.head, a.state().joints.head) <=
            cfg.max_head_rate * kDt + 1e-3);
      CHECK(rotation_angle_between(before.torso, a.state().joints.torso) <=
            cfg.max_torso_rate * kDt + 1e-3);
    }
  }

  TEST_CASE("a head turned by look-at turns the posed head towards the target") {
    const CharacterModel& m = person();
    Animator a(m);
    CharacterInput in;
    in.heading = 0.0;
    a.reset(in);
    const glm::dvec3 target(0.0, 5.0, 1.6);  // 90 degrees to the left
    for (int i = 0; i < 50; ++i) {
      in.joints = look_at(in.position, in.heading, target, 1.6, a.config().torso_limits,
                          a.config().head_limits, &a.state().joints);
      a.step(in, kDt);
    }
    const PersonPose pose = pose_person(m, a.state(), 1);
    // The nose is the skin vertex furthest from the head centre in the head frame: find the
    // skin vertex with the largest y (left), which must be well to the left of the centre.
    const Mesh& skin = pose.meshes[4];
    float max_y = -1e9f, max_x = -1e9f;
    for (const glm::vec3& p : skin.positions) {
      if (p.z > 1.3f) {
        max_y = std::max(max_y, p.y);
        max_x = std::max(max_x, p.x);
      }
    }
    CHECK(max_y > max_x);  // the face now points along +y
  }

  TEST_CASE("bad input to the animator throws synmov::Error") {
    const CharacterModel& m = person();
    Animator a(m);
    CharacterInput in;
    a.reset(in);
    CharacterInput bad = in;
    bad.velocity.x = std::nan("");
    CHECK_THROWS_AS(a.step(bad, kDt), Error);
    CHECK_THROWS_AS(a.step(in, 0.0), Error);
    CHECK_THROWS_AS(a.step(in, -1.0), Error);
    bad = in;
    bad.joints = JointRotations{glm::quat(2, 0, 0, 0), glm::quat(1, 0, 0, 0)};
    CHECK_THROWS_AS(a.step(bad, kDt), Error);
  }
}

TEST_SUITE("characters") {
  TEST_CASE("a class change blends from the temporary key frame over the transition time") {
    const CharacterModel& m = person();
    AnimatorConfig cfg;
    Animator a(m, cfg);
    CharacterInput in;
    in.velocity = {1.2, 0.0};
    a.reset(in);
    for (int i = 0; i < 13; ++i) a.step(in, kDt);
    REQUIRE(a.state().anim == AnimClass::Walk);
    const PersonPose before = pose_person(m, a.state(), 1);
    in.velocity = {-1.0, 0.0};  // walk backwards now
    a.step(in, kDt);
    CHECK(a.state().anim == AnimClass::WalkBack);
    CHECK(a.state().in_transition);
    // The first blended frame is dt / T of the way from the key frame: close to the last pose
    // (the body moves back by 4 cm, the blend adds at most a sixth of the pose difference).
    const PersonPose first = pose_person(m, a.state(), 1);
    CHECK(max_vertex_jump(before, first) < 0.15);
    int frames_in_transition = 1;
    while (a.state().in_transition && frames_in_transition < 100) {
      a.step(in, kDt);
      ++frames_in_transition;
    }
    // 0.25 s at 25 fps: frames at elapsed 0.04 ... 0.24 blend, the one at 0.28 is live.
    CHECK(frames_in_transition == 7);
    // The live pose of the new class equals a fresh evaluation without the key frame.
    CharacterState live = a.state();
    live.in_transition = false;
    CHECK(max_vertex_jump(pose_person(m, a.state(), 1), pose_person(m, live, 1)) == 0.0);
  }

  TEST_CASE("posed people go into a draw list with their instance ids and materials") {
    const CharacterModel& m = person();
    Scene scene;
    scene.ambient = glm::vec3(0.2f);
    StaticGeometry statics;
    statics.materials = {Material{glm::vec3(0.5f)}};
    std::vector<Mesh> dynamic;
    std::vector<Material> materials;
    for (std::uint16_t id : {std::uint16_t(4), std::uint16_t(9)}) {
      Animator a(m);
      CharacterInput in;
      in.position = glm::dvec3(0.5 * id, 0.0, 0.0);
      a.reset(in);
      append_pose(pose_person(m, a.state(), id), dynamic, materials);
    }
    CHECK(materials.size() == 2 * m.materials.size());
    Camera cam;  // at the origin looking along +z: turn it to look along +x from behind
    cam.R = glm::dmat3(glm::dvec3(0, 0, 1), glm::dvec3(-1, 0, 0), glm::dvec3(0, -1, 0));
    cam.t = -(cam.R * glm::dvec3(-4.0, 2.0, 1.0));
    const DrawList list = make_draw_list(scene, statics, dynamic, materials, cam);
    std::set<std::uint16_t> ids;
    for (const DrawBatch& b : list.batches) {
      ids.insert(b.instance_id);
      CHECK(b.material >= 1);  // after the one static material
    }
    CHECK(ids == std::set<std::uint16_t>{4, 9});
  }

  TEST_CASE("validate_model names what is wrong") {
    CharacterModel m = person();
    m.classes[int(AnimClass::Run)].legs.count = 1000;
    try {
      validate_model(m);
      FAIL("accepted a range past the frames");
    } catch (const SceneError& e) {
      CHECK(e.json_path() == "/classes/run/legs");
    }
    m = person();
    m.legs.surfaces[0].indices[5] = 1u << 30;
    CHECK_THROWS_AS(validate_model(m), SceneError);
    m = person();
    m.torso.tags[3].origin.x = std::nanf("");
    CHECK_THROWS_AS(validate_model(m), SceneError);
    m = person();
    m.tag_head = 4;
    CHECK_THROWS_AS(Animator{m}, SceneError);
  }
}
