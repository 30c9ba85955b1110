// Class selection, phase, transitions through a temporary key frame, joint control, look-at.
#include <algorithm>
#include <cmath>
#include <string>

#include "synmov/characters.h"

namespace synmov {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// A blended normal shorter than this (unitless) came from two nearly opposite normals; the
/// blend then keeps one of them instead of normalising noise.
constexpr float kMinBlendedNormal = 1e-6f;
/// Client joint quaternions must have length 1 within this (unitless).
constexpr float kUnitQuatTolerance = 1e-3f;
/// Yaw (radians) below which a previous look-at rotation counts as straight ahead.
constexpr double kStraightAheadYaw = 1e-6;

double wrap_angle(double a) {
  a = std::remainder(a, 2 * kPi);  // (-pi, pi]
  return a;
}

double frac(double x) {
  const double f = x - std::floor(x);
  return f >= 1.0 ? 0.0 : f;
}

enum class Sector { None, Forward, Left, Right, Back };

Sector sector_of(AnimClass c) {
  switch (c) {
    case AnimClass::Walk:
    case AnimClass::Run:
      return Sector::Forward;
    case AnimClass::StrideLeft:
      return Sector::Left;
    case AnimClass::StrideRight:
      return Sector::Right;
    case AnimClass::WalkBack:
      return Sector::Back;
    case AnimClass::Idle:
      return Sector::None;
  }
  return Sector::None;
}

/// Whether direction phi lies in sector s widened by `margin` on each side.
bool in_sector(Sector s, double phi, double hw, double margin) {
  const double a = std::fabs(phi);
  switch (s) {
    case Sector::Forward:
      return a <= hw + margin;
    case Sector::Back:
      return a >= kPi - hw - margin;
    case Sector::Left:
      return phi >= hw - margin && phi <= kPi - hw + margin;
    case Sector::Right:
      return phi <= -(hw - margin) && phi >= -(kPi - hw + margin);
    case Sector::None:
      return false;
  }
  return false;
}

void check_finite(double v, const char* what) {
  if (!std::isfinite(v)) throw Error(std::string("Animator: ") + what + " is not finite.");
}

glm::dmat3 rot_z(double a) {
  const double c = det::cos(a), s = det::sin(a);
  return glm::dmat3(glm::dvec3(c, s, 0), glm::dvec3(-s, c, 0), glm::dvec3(0, 0, 1));
}

/// Interpolated frame of a part: frames i0, i1 with weight w of i1.
struct FramePick {
  int i0 = 0, i1 = 0;
  float w = 0;
};

FramePick pick(const FrameRange& r, double phase) {
  const double f = frac(phase) * r.count;
  int k = int(std::floor(f));
  if (k >= r.count) k = r.count - 1;
  FramePick p;
  p.i0 = r.first + k;
  p.i1 = r.first + (k + 1) % r.count;
  p.w = float(f - k);
  return p;
}

void eval_part(const Part& part, const FramePick& fp, std::vector<std::vector<glm::vec3>>& pos,
               std::vector<std::vector<glm::vec3>>& nrm, std::vector<TagFrame>& tags) {
  pos.resize(part.surfaces.size());
  nrm.resize(part.surfaces.size());
  for (std::size_t si = 0; si < part.surfaces.size(); ++si) {
    const Surface& s = part.surfaces[si];
    const std::size_t n = s.vertex_count;
    pos[si].resize(n);
    nrm[si].resize(n);
    const glm::vec3* p0 = s.positions.data() + std::size_t(fp.i0) * n;
    const glm::vec3* p1 = s.positions.data() + std::size_t(fp.i1) * n;
    const glm::vec3* n0 = s.normals.data() + std::size_t(fp.i0) * n;
    const glm::vec3* n1 = s.normals.data() + std::size_t(fp.i1) * n;
    for (std::size_t v = 0; v < n; ++v) {
      pos[si][v] = p0[v] + fp.w * (p1[v] - p0[v]);
      const glm::vec3 nn = n0[v] + fp.w * (n1[v] - n0[v]);
      const float len = glm::length(nn);
      // Opposite normals at the two frames blend to zero; keep the first frame's then.
      nrm[si][v] = len > kMinBlendedNormal ? nn / len : n0[v];
    }
  }
  const std::size_t nt = part.tag_names.size();
  tags.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const TagFrame& a = part.tags[std::size_t(fp.i0) * nt + t];
    const TagFrame& b = part.tags[std::size_t(fp.i1) * nt + t];
    tags[t].origin = a.origin + fp.w * (b.origin - a.origin);
    tags[t].rotation = slerp_shortest(a.rotation, b.rotation, fp.w);
  }
}

void blend_into(LocalPose& live, const LocalPose& from, float w) {
  for (int p = 0; p < 3; ++p) {
    for (std::size_t s = 0; s < live.positions[p].size(); ++s)
      for (std::size_t v = 0; v < live.positions[p][s].size(); ++v) {
        const glm::vec3 a = from.positions[p][s][v], b = live.positions[p][s][v];
        live.positions[p][s][v] = a + w * (b - a);
        const glm::vec3 na = from.normals[p][s][v], nb = live.normals[p][s][v];
        const glm::vec3 nn = na + w * (nb - na);
        const float len = glm::length(nn);
        live.normals[p][s][v] = len > kMinBlendedNormal ? nn / len : nb;
      }
    for (std::size_t t = 0; t < live.tags[p].size(); ++t) {
      const TagFrame a = from.tags[p][t], b = live.tags[p][t];
      live.tags[p][t].origin = a.origin + w * (b.origin - a.origin);
      live.tags[p][t].rotation = slerp_shortest(a.rotation, b.rotation, w);
    }
  }
}

}  // namespace

std::string_view anim_class_name(AnimClass c) {
  switch (c) {
    case AnimClass::Idle:
      return "idle";
    case AnimClass::Walk:
      return "walk";
    case AnimClass::Run:
      return "run";
    case AnimClass::StrideLeft:
      return "stride_left";
    case AnimClass::StrideRight:
      return "stride_right";
    case AnimClass::WalkBack:
      return "walk_back";
  }
  return "?";
}

AnimClass select_class(glm::dvec2 v, AnimClass current, const ClassSelectionConfig& cfg) {
  const double speed = glm::length(v);
  const bool was_moving = current != AnimClass::Idle;
  const bool moving = was_moving ? speed >= cfg.walk_to_idle : speed > cfg.idle_to_walk;
  if (!moving) return AnimClass::Idle;
  const double phi = det::atan2(v.y, v.x);
  const double hw = cfg.sector_half_width;
  Sector sector = sector_of(current);
  if (!in_sector(sector, phi, hw, cfg.sector_hysteresis)) {
    const double a = std::fabs(phi);
    if (a <= hw)
      sector = Sector::Forward;
    else if (a >= kPi - hw)
      sector = Sector::Back;
    else
      sector = phi > 0 ? Sector::Left : Sector::Right;
  }
  switch (sector) {
    case Sector::Forward: {
      const bool run =
          current == AnimClass::Run ? speed >= cfg.run_to_walk : speed > cfg.walk_to_run;
      return run ? AnimClass::Run : AnimClass::Walk;
    }
    case Sector::Left:
      return AnimClass::StrideLeft;
    case Sector::Right:
      return AnimClass::StrideRight;
    case Sector::Back:
      return AnimClass::WalkBack;
    case Sector::None:
      break;
  }
  return AnimClass::Idle;
}

LocalPose evaluate_local_pose(const CharacterModel& model, const CharacterState& state,
                              const AnimatorConfig& config) {
  const ClassAnimation& ca = model.classes[int(state.anim)];
  LocalPose pose;
  eval_part(model.legs, pick(ca.legs, state.phase), pose.positions[0], pose.normals[0],
            pose.tags[0]);
  const double torso_phase =
      ca.torso.period > 0 ? state.torso_clock / ca.torso.period : state.phase;
  eval_part(model.torso, pick(ca.torso, torso_phase), pose.positions[1], pose.normals[1],
            pose.tags[1]);
  eval_part(model.head, FramePick{}, pose.positions[2], pose.normals[2], pose.tags[2]);
  if (state.in_transition && config.transition_time > 0) {
    const double w = std::clamp(state.transition_elapsed / config.transition_time, 0.0, 1.0);
    blend_into(pose, state.transition_from, float(w));
  }
  return pose;
}

Animator::Animator(const CharacterModel& model, AnimatorConfig config)
    : model_(&model), config_(config) {
  validate_model(model);
  if (!(config_.transition_time >= 0) || !std::isfinite(config_.transition_time))
    throw Error("AnimatorConfig: transition_time must be finite and >= 0.");
}

namespace {

glm::dvec2 to_person(const CharacterInput& in) {
  const double c = det::cos(in.heading), s = det::sin(in.heading);
  return {c * in.velocity.x + s * in.velocity.y, -s * in.velocity.x + c * in.velocity.y};
}

void check_input(const CharacterInput& in) {
  check_finite(in.position.x, "position.x");
  check_finite(in.position.y, "position.y");
  check_finite(in.position.z, "position.z");
  check_finite(in.velocity.x, "velocity.x");
  check_finite(in.velocity.y, "velocity.y");
  check_finite(in.heading, "heading");
  if (in.joints) {
    for (const glm::quat& q : {in.joints->torso, in.joints->head}) {
      const float len = glm::length(q);
      if (!std::isfinite(len) || std::fabs(len - 1.0f) > kUnitQuatTolerance)
        throw Error("Animator: a joint rotation is not a unit quaternion.");
    }
  }
}

double legs_yaw_target(const CharacterModel& m, const AnimatorConfig& cfg, AnimClass c,
                       glm::dvec2 vp) {
  if (!cfg.align_legs_to_velocity || c == AnimClass::Idle || glm::length(vp) <= 0.0) return 0.0;
  return wrap_angle(det::atan2(vp.y, vp.x) - m.classes[int(c)].motion_yaw);
}

glm::quat approach(const glm::quat& cur, const glm::quat& target, double max_angle) {
  const double ang = rotation_angle_between(cur, target);
  if (ang <= max_angle) return target;
  return slerp_shortest(cur, target, float(max_angle / ang));
}

}  // namespace

void Animator::reset(const CharacterInput& input) {
  check_input(input);
  state_ = CharacterState{};
  const glm::dvec2 vp = to_person(input);
  state_.anim = select_class(vp, AnimClass::Idle, config_.selection);
  state_.position = input.position;
  state_.heading = input.heading;
  state_.velocity = input.velocity;
  state_.legs_yaw = legs_yaw_target(*model_, config_, state_.anim, vp);
  if (input.joints) {
    state_.joints.torso = config_.torso_limits.clamp(input.joints->torso);
    state_.joints.head = config_.head_limits.clamp(input.joints->head);
  }
}

void Animator::step(const CharacterInput& input, double dt) {
  check_input(input);
  if (!(dt > 0) || !std::isfinite(dt)) throw Error("Animator: dt must be finite and > 0.");
  const glm::dvec2 vp = to_person(input);
  const double speed = glm::length(vp);
  const AnimClass next = select_class(vp, state_.anim, config_.selection);
  if (next != state_.anim) {
    // Figure 6: the pose shown last becomes a temporary key frame the new class blends from.
    LocalPose snapshot = evaluate_local_pose(*model_, state_, config_);
    state_.anim = next;
    if (config_.match_phase_on_transition) {
      // Start the new cycle where its legs are closest to the snapshot (16 candidate phases,
      // first minimum wins: deterministic).
      constexpr int kCandidates = 16;
      double best = -1;
      double best_phase = 0;
      CharacterState probe = state_;
      probe.in_transition = false;
      for (int j = 0; j < kCandidates; ++j) {
        probe.phase = double(j) / kCandidates;
        const LocalPose p = evaluate_local_pose(*model_, probe, config_);
        double err = 0;
        for (std::size_t s = 0; s < p.positions[0].size(); ++s)
          for (std::size_t v = 0; v < p.positions[0][s].size(); ++v) {
            const glm::dvec3 d = glm::dvec3(p.positions[0][s][v] - snapshot.positions[0][s][v]);
            err += glm::dot(d, d);
          }
        if (best < 0 || err < best) {
          best = err;
          best_phase = probe.phase;
        }
      }
      state_.phase = best_phase;
    }
    state_.transition_from = std::move(snapshot);
    state_.in_transition = config_.transition_time > 0;
    state_.transition_elapsed = 0;
  }
  // Phase: distance / cycle distance for moving classes (no foot sliding), time for Idle.
  const ClassAnimation& ca = model_->classes[int(state_.anim)];
  if (state_.anim == AnimClass::Idle) {
    state_.phase = frac(state_.phase + dt / ca.idle_period);
  } else {
    state_.phase = frac(state_.phase + speed * dt / ca.cycle_distance);
  }
  state_.torso_clock += dt;
  state_.distance += speed * dt;
  if (state_.in_transition) {
    state_.transition_elapsed += dt;
    if (state_.transition_elapsed >= config_.transition_time) {
      state_.in_transition = false;
      state_.transition_from = LocalPose{};
    }
  }
  // Legs turn towards the travel direction at a bounded rate.
  const double target_yaw = legs_yaw_target(*model_, config_, state_.anim, vp);
  const double dyaw = wrap_angle(target_yaw - state_.legs_yaw);
  const double max_dyaw = config_.max_legs_yaw_rate * dt;
  state_.legs_yaw = wrap_angle(state_.legs_yaw + std::clamp(dyaw, -max_dyaw, max_dyaw));
  // Joints: clamp the targets, approach them along the shortest arc at bounded rates.
  JointRotations target;
  if (input.joints) target = *input.joints;
  target.torso = config_.torso_limits.clamp(target.torso);
  target.head = config_.head_limits.clamp(target.head);
  state_.joints.torso = config_.torso_limits.clamp(
      approach(state_.joints.torso, target.torso, config_.max_torso_rate * dt));
  state_.joints.head = config_.head_limits.clamp(
      approach(state_.joints.head, target.head, config_.max_head_rate * dt));
  state_.position = input.position;
  state_.heading = input.heading;
  state_.velocity = input.velocity;
}

JointRotations joints_from_body_angles(double torso_yaw, double head_yaw, double head_pitch) {
  JointRotations out;
  out.torso = quat_from_ypr(torso_yaw, 0.0, 0.0);
  out.head = quat_from_ypr(head_yaw - torso_yaw, head_pitch, 0.0);
  return out;
}

JointRotations look_at(const glm::dvec3& position, double heading, const glm::dvec3& target,
                       double eye_height, const JointLimits& torso_limits,
                       const JointLimits& head_limits, const JointRotations* previous) {
  const glm::dvec3 d = target - (position + glm::dvec3(0, 0, eye_height));
  const glm::dvec3 dp = glm::transpose(rot_z(heading)) * d;
  JointRotations out;
  // Targets closer than this (metres) to the eyes give no direction: keep looking ahead.
  constexpr double kMinDistance = 1e-6;
  if (!(glm::length(dp) > kMinDistance)) return previous ? *previous : out;
  double yaw = det::atan2(dp.y, dp.x);
  const double pitch = det::atan2(-dp.z, det::hypot(dp.x, dp.y));
  // Straight behind (within this many radians of pi) the side is kept from the previous
  // rotation, so the choice does not flip between +pi and -pi.
  constexpr double kBehind = 1e-3;
  if (std::fabs(yaw) > kPi - kBehind) {
    double side = 1.0;
    if (previous) {
      const double prev_yaw = ypr_from_quat(previous->torso).x + ypr_from_quat(previous->head).x;
      if (std::fabs(prev_yaw) > kStraightAheadYaw) side = prev_yaw > 0 ? 1.0 : -1.0;
    }
    yaw = side * std::fabs(yaw);
  }
  // Figure 5: the head turns first, the torso takes what the head cannot.
  const double head_yaw = std::clamp(yaw, head_limits.yaw_min, head_limits.yaw_max);
  const double torso_yaw = std::clamp(yaw - head_yaw, torso_limits.yaw_min, torso_limits.yaw_max);
  const double head_pitch = std::clamp(pitch, head_limits.pitch_min, head_limits.pitch_max);
  const double torso_pitch =
      std::clamp(pitch - head_pitch, torso_limits.pitch_min, torso_limits.pitch_max);
  out.torso = torso_limits.clamp(quat_from_ypr(torso_yaw, torso_pitch, 0.0));
  out.head = head_limits.clamp(quat_from_ypr(head_yaw, head_pitch, 0.0));
  return out;
}

// ---------------------------------------------------------------------------------------------
// Checkpoints. The transition pose is stored as it is (not re-evaluated): it is a snapshot of
// a blended pose that the key frames alone do not give back.

namespace {

void write_pose(BinaryWriter& w, const LocalPose& p) {
  for (int part = 0; part < 3; ++part) {
    for (const auto* lists : {&p.positions[part], &p.normals[part]})
      w.vec(*lists, [](BinaryWriter& w2, const std::vector<glm::vec3>& vs) {
        w2.vec(vs, [](BinaryWriter& w3, glm::vec3 v) { w3.fvec3(v); });
      });
    w.vec(p.tags[part], [](BinaryWriter& w2, const TagFrame& t) {
      w2.fvec3(t.origin);
      w2.fquat(t.rotation);
    });
  }
}

LocalPose read_pose(BinaryReader& r) {
  LocalPose p;
  auto read_lists = [&r](const char* field) {
    return r.vec<std::vector<glm::vec3>>(field, 8, [field](BinaryReader& r2) {
      return r2.vec<glm::vec3>(field, 12, [field](BinaryReader& r3) { return r3.fvec3(field); });
    });
  };
  for (int part = 0; part < 3; ++part) {
    p.positions[part] = read_lists("transition pose positions");
    p.normals[part] = read_lists("transition pose normals");
    p.tags[part] = r.vec<TagFrame>("transition pose tags", 28, [](BinaryReader& r2) {
      TagFrame t;
      t.origin = r2.fvec3("transition pose tag origin");
      t.rotation = r2.fquat("transition pose tag rotation");
      return t;
    });
  }
  return p;
}

bool same_shape(const LocalPose& a, const LocalPose& b) {
  for (int part = 0; part < 3; ++part) {
    if (a.positions[part].size() != b.positions[part].size() ||
        a.normals[part].size() != b.normals[part].size() ||
        a.tags[part].size() != b.tags[part].size())
      return false;
    for (std::size_t s = 0; s < a.positions[part].size(); ++s)
      if (a.positions[part][s].size() != b.positions[part][s].size()) return false;
    for (std::size_t s = 0; s < a.normals[part].size(); ++s)
      if (a.normals[part][s].size() != b.normals[part][s].size()) return false;
  }
  return true;
}

}  // namespace

void write_character_state(BinaryWriter& w, const CharacterState& s) {
  w.u8(std::uint8_t(s.anim));
  w.f64(s.phase);
  w.f64(s.torso_clock);
  w.f64(s.legs_yaw);
  w.f64(s.distance);
  w.vec3(s.position);
  w.f64(s.heading);
  w.vec2(s.velocity);
  w.fquat(s.joints.torso);
  w.fquat(s.joints.head);
  w.boolean(s.in_transition);
  w.f64(s.transition_elapsed);
  write_pose(w, s.transition_from);
}

CharacterState read_character_state(BinaryReader& r) {
  CharacterState s;
  const std::size_t at = r.offset();
  const std::uint8_t anim = r.u8("animation class");
  if (anim >= kAnimClassCount)
    r.fail("animation class " + std::to_string(anim) + " is not one of the " +
               std::to_string(kAnimClassCount) + " classes",
           at);
  s.anim = AnimClass(anim);
  s.phase = r.f64("animation phase");
  s.torso_clock = r.f64("torso clock");
  s.legs_yaw = r.f64("legs yaw");
  s.distance = r.f64("distance walked");
  s.position = r.vec3("animator position");
  s.heading = r.f64("animator heading");
  s.velocity = r.vec2("animator velocity");
  s.joints.torso = r.fquat("torso joint");
  s.joints.head = r.fquat("head joint");
  s.in_transition = r.boolean("in transition");
  s.transition_elapsed = r.f64("transition elapsed");
  s.transition_from = read_pose(r);
  return s;
}

void Animator::restore(const CharacterState& s) {
  const auto finite = [](double v) { return std::isfinite(v); };
  const auto finite_q = [](glm::quat q) {
    return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
  };
  if (int(s.anim) >= kAnimClassCount)
    throw Error("characters: restored animator state has an unknown animation class");
  if (!(s.phase >= 0.0 && s.phase <= 1.0) || !finite(s.torso_clock) || !finite(s.legs_yaw) ||
      !finite(s.distance) || !finite(s.position.x) || !finite(s.position.y) ||
      !finite(s.position.z) || !finite(s.heading) || !finite(s.velocity.x) ||
      !finite(s.velocity.y) || !finite(s.transition_elapsed) || !finite_q(s.joints.torso) ||
      !finite_q(s.joints.head))
    throw Error(
        "characters: restored animator state has a non-finite value or a phase outside [0, 1]");
  if (s.in_transition) {
    CharacterState probe = s;
    probe.in_transition = false;
    probe.transition_from = LocalPose{};
    if (!same_shape(s.transition_from, evaluate_local_pose(*model_, probe, config_)))
      throw Error("characters: restored animator state's transition pose does not fit model '" +
                  model_->name + "'");
  }
  state_ = s;
}

}  // namespace synmov
