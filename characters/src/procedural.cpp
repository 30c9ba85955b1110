// The built-in procedural person: ellipsoids and tubes (each a closed, outward-oriented
// 2-manifold) whose key frames are generated from a simple gait model.
#include <algorithm>
#include <cmath>

#include "synmov/characters.h"

namespace synmov {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Appends the vertices of one frame of one surface; the triangle list is recorded on the first
/// frame only and every later frame must append the same number of vertices.
class SurfaceBuilder {
 public:
  SurfaceBuilder(Surface& s, bool first_frame, double detail)
      : s_(s), first_(first_frame), detail_(detail) {}
  /// A segment count scaled by the mesh detail, at least `min`.
  int scaled(int n, int min) const { return std::max(min, int(std::lround(n * detail_))); }
  std::uint32_t vertex(const glm::dvec3& p, const glm::dvec3& n) {
    s_.positions.push_back(glm::vec3(p));
    s_.normals.push_back(glm::vec3(glm::normalize(n)));
    return count_++;
  }
  void tri(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (first_) {
      s_.indices.push_back(base_ + a);
      s_.indices.push_back(base_ + b);
      s_.indices.push_back(base_ + c);
    }
  }
  /// Start a primitive: local vertex numbers restart at the current count.
  std::uint32_t begin() {
    base_ = 0;
    return count_;
  }
  std::uint32_t count() const { return count_; }

 private:
  Surface& s_;
  bool first_;
  double detail_;
  std::uint32_t count_ = 0, base_ = 0;
};

/// Ellipsoid: axes = columns of `axes` (orthonormal, right-handed), radii along them.
void add_ellipsoid(SurfaceBuilder& b, const glm::dvec3& centre, const glm::dmat3& axes,
                   const glm::dvec3& radii, int slices, int stacks) {
  slices = b.scaled(slices, 4);
  stacks = b.scaled(stacks, 3);
  const std::uint32_t north = b.vertex(centre + axes * glm::dvec3(0, 0, radii.z), axes[2]);
  std::vector<std::uint32_t> ring_start;
  for (int i = 1; i < stacks; ++i) {
    const double th = kPi * i / stacks;
    ring_start.push_back(b.count());
    for (int j = 0; j < slices; ++j) {
      const double ph = 2 * kPi * j / slices;
      const glm::dvec3 l(radii.x * det::sin(th) * det::cos(ph),
                         radii.y * det::sin(th) * det::sin(ph), radii.z * det::cos(th));
      const glm::dvec3 n(l.x / (radii.x * radii.x), l.y / (radii.y * radii.y),
                         l.z / (radii.z * radii.z));
      b.vertex(centre + axes * l, axes * n);
    }
  }
  const std::uint32_t south = b.vertex(centre - axes * glm::dvec3(0, 0, radii.z), -axes[2]);
  auto at = [&](int ring, int j) {
    return ring_start[ring] + std::uint32_t((j + slices) % slices);
  };
  for (int j = 0; j < slices; ++j) b.tri(north, at(0, j), at(0, j + 1));
  for (int i = 0; i + 1 < stacks - 1; ++i)
    for (int j = 0; j < slices; ++j) {
      const auto a = at(i, j), bb = at(i, j + 1), c = at(i + 1, j), d = at(i + 1, j + 1);
      b.tri(a, c, d);
      b.tri(a, d, bb);
    }
  for (int j = 0; j < slices; ++j) b.tri(south, at(stacks - 2, j + 1), at(stacks - 2, j));
}

struct Ring {
  glm::dvec3 centre;
  double r_side, r_front;  ///< radii along the side (ref) axis and the other axis
};

/// Tube through ring centres with elliptic rings, capped flat at both ends. `ref` picks the
/// side axis of every ring (projected perpendicular to the tangent) so rings do not twist.
void add_tube(SurfaceBuilder& b, const std::vector<Ring>& rings, const glm::dvec3& ref,
              int slices) {
  slices = b.scaled(slices, 4);
  const std::size_t n = rings.size();
  std::vector<std::uint32_t> start(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3 prev = rings[i == 0 ? 0 : i - 1].centre;
    const glm::dvec3 next = rings[i + 1 == n ? n - 1 : i + 1].centre;
    const glm::dvec3 t = glm::normalize(next - prev);
    const glm::dvec3 u = glm::normalize(ref - glm::dot(ref, t) * t);
    const glm::dvec3 w = glm::cross(t, u);
    start[i] = b.count();
    for (int j = 0; j < slices; ++j) {
      const double ph = 2 * kPi * j / slices;
      const double c = det::cos(ph), s = det::sin(ph);
      const glm::dvec3 p = rings[i].centre + rings[i].r_side * c * u + rings[i].r_front * s * w;
      const glm::dvec3 nn = (c / rings[i].r_side) * u + (s / rings[i].r_front) * w;
      b.vertex(p, nn);
    }
  }
  const glm::dvec3 t0 = glm::normalize(rings[1].centre - rings[0].centre);
  const glm::dvec3 t1 = glm::normalize(rings[n - 1].centre - rings[n - 2].centre);
  const std::uint32_t cap0 = b.vertex(rings[0].centre, -t0);
  const std::uint32_t cap1 = b.vertex(rings[n - 1].centre, t1);
  auto at = [&](std::size_t ring, int j) {
    return start[ring] + std::uint32_t((j + slices) % slices);
  };
  // Rings run from the start ("south") to the end ("north"); quads as on the ellipsoid with
  // the upper ring = ring i + 1.
  for (std::size_t i = 0; i + 1 < n; ++i)
    for (int j = 0; j < slices; ++j) {
      const auto a = at(i + 1, j), bb = at(i + 1, j + 1), c = at(i, j), d = at(i, j + 1);
      b.tri(a, c, d);
      b.tri(a, d, bb);
    }
  for (int j = 0; j < slices; ++j) b.tri(cap1, at(n - 1, j), at(n - 1, j + 1));
  for (int j = 0; j < slices; ++j) b.tri(cap0, at(0, j + 1), at(0, j));
}

/// Rings along a polyline with radii interpolated linearly between key points.
std::vector<Ring> rings_along(const std::vector<glm::dvec3>& pts,
                              const std::vector<glm::dvec2>& radii, int per_segment) {
  std::vector<Ring> out;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i)
    for (int k = 0; k < per_segment; ++k) {
      const double f = double(k) / per_segment;
      const glm::dvec2 r = glm::mix(radii[i], radii[i + 1], f);
      out.push_back({glm::mix(pts[i], pts[i + 1], f), r.x, r.y});
    }
  out.push_back({pts.back(), radii.back().x, radii.back().y});
  return out;
}

glm::dmat3 rot_y(double a) {
  const double c = det::cos(a), s = det::sin(a);
  return glm::dmat3(glm::dvec3(c, 0, -s), glm::dvec3(0, 1, 0), glm::dvec3(s, 0, c));
}

/// Orthonormal axes with z along `z_axis` and x as close as possible to `x_hint`.
glm::dmat3 axes_from_z(const glm::dvec3& z_axis, const glm::dvec3& x_hint) {
  const glm::dvec3 z = glm::normalize(z_axis);
  const glm::dvec3 x = glm::normalize(x_hint - glm::dot(x_hint, z) * z);
  return glm::dmat3(x, glm::cross(z, x), z);
}

/// Height the foot rises while lifting off / sinks while landing, metres (scale 1).
constexpr double kContactLift = 0.02;

struct Gait {
  double cycle = 0;       ///< cycle distance, metres (at scale 1)
  double stance = 0.5;    ///< flat-foot stance fraction of the cycle, a multiple of 1/K
  double lift = 0.1;      ///< swing foot lift, metres (scale 1)
  double motion_yaw = 0;  ///< radians
  double foot_width = 0.09;
  double arm_swing = 0.3, elbow = 0.3, lean = 0.0;
};

Gait gait_for(AnimClass c) {
  switch (c) {
    case AnimClass::Idle:
      return {0.0, 1.0, 0.0, 0.0, 0.09, 0.03, 0.12, 0.0};
    case AnimClass::Walk:
      return {1.30, 0.375, 0.10, 0.0, 0.09, 0.35, 0.30, 0.03};
    case AnimClass::Run:
      return {1.80, 0.25, 0.18, 0.0, 0.09, 0.55, 1.05, 0.12};
    case AnimClass::StrideLeft:
      return {0.60, 0.375, 0.07, kPi / 2, 0.13, 0.08, 0.20, 0.0};
    case AnimClass::StrideRight:
      return {0.60, 0.375, 0.07, -kPi / 2, 0.13, 0.08, 0.20, 0.0};
    case AnimClass::WalkBack:
      return {0.90, 0.375, 0.07, kPi, 0.09, 0.20, 0.25, -0.03};
  }
  return {};
}

struct Body {
  double s = 1, b = 1;  // scale (height / 1.75 m), build
  double ankle_h, thigh, shin, hip_stand, hip_w;
};

void build_frame(CharacterModel& m, const PersonParams& pp, const Body& body, AnimClass cls,
                 double phase, bool first) {
  const double s = body.s, bw = body.b;
  const Gait g = gait_for(cls);
  const bool idle = cls == AnimClass::Idle;
  const double L = g.cycle * s, beta = g.stance;
  const glm::dvec2 dir(det::cos(g.motion_yaw), det::sin(g.motion_yaw));
  const double leg_len = body.thigh + body.shin;
  // Reach limit: a leg is never straightened beyond this fraction of its length, so the IK
  // always reaches the planted foot (which therefore never slides).
  constexpr double kMaxReach = 0.995;

  // ---- feet
  struct Foot {
    glm::dvec3 ankle;
    double pitch;
  } feet[2];
  const double sway = idle ? 0.012 * s * det::sin(2 * kPi * phase) : 0.0;
  for (int leg = 0; leg < 2; ++leg) {
    const double side = leg == 0 ? 1.0 : -1.0;  // left, right
    double along = 0, lift = 0, pitch = 0;
    if (!idle) {
      // Key frames are 1/K of a cycle apart and blended linearly, so the foot is planted in
      // whole key intervals: flat stance for `beta`, then one interval lifting off and one
      // landing, both moving back at the stance rate (standing still in the world) while the
      // foot rises or sinks kContactLift; the swing in between is linear.
      const double step = 1.0 / kProceduralFramesPerCycle;
      const double lift_off = beta + step, land = 1.0 - step;
      const double z1 = kContactLift * s;
      const double u = std::fmod(phase + (leg == 0 ? 0.0 : 0.5), 1.0);
      const double a_back = -beta * L / 2 - L * step, a_front = beta * L / 2 + L * step;
      if (u < beta) {
        along = beta * L * (0.5 - u / beta);
      } else if (u < lift_off) {
        along = -beta * L / 2 - L * (u - beta);
        lift = z1 * (u - beta) / step;
      } else if (u < land) {
        const double tau = (u - lift_off) / (land - lift_off);
        along = a_back + (a_front - a_back) * tau;
        lift = z1 + (g.lift * s - z1) * det::sin(kPi * tau);
        pitch = -0.25 * det::sin(kPi * tau);  // toe up during the swing
      } else {
        along = a_front - L * (u - land);
        lift = z1 * (1.0 - (u - land) / step);
      }
    }
    const double fw = g.foot_width * s * bw;
    feet[leg].ankle = glm::dvec3(along * dir.x, along * dir.y + side * fw, body.ankle_h + lift);
    feet[leg].pitch = pitch;
  }
  // ---- hip height: standing height, lowered so both ankles are within reach.
  double hip_z = body.hip_stand;
  for (int leg = 0; leg < 2; ++leg) {
    const double side = leg == 0 ? 1.0 : -1.0;
    const glm::dvec2 d(feet[leg].ankle.x, feet[leg].ankle.y - (sway + side * body.hip_w));
    const double reach = kMaxReach * leg_len;
    const double r2 = reach * reach - glm::dot(d, d);
    SYNMOV_INVARIANT(r2 > 0, "procedural_gait_reachable");
    hip_z = std::min(hip_z, feet[leg].ankle.z + std::sqrt(r2));
  }
  const glm::dvec3 pelvis(0, sway, hip_z);

  // ---- legs part
  {
    Surface& trousers = m.legs.surfaces[0];
    Surface& shoes = m.legs.surfaces[1];
    SurfaceBuilder bt(trousers, first, pp.mesh_detail), bs(shoes, first, pp.mesh_detail);
    bt.begin();
    add_ellipsoid(bt, pelvis + glm::dvec3(0, 0, 0.03 * s), glm::dmat3(1.0),
                  glm::dvec3(0.11 * s * bw, 0.165 * s * bw, 0.11 * s), 16, 8);
    for (int leg = 0; leg < 2; ++leg) {
      const double side = leg == 0 ? 1.0 : -1.0;
      const glm::dvec3 hip = pelvis + glm::dvec3(0, side * body.hip_w, 0);
      const glm::dvec3 ankle = feet[leg].ankle;
      glm::dvec3 e = ankle - hip;
      double dist = glm::length(e);
      e /= dist;
      dist = std::min(dist, kMaxReach * leg_len);
      const double a = (body.thigh * body.thigh - body.shin * body.shin + dist * dist) / (2 * dist);
      const double h = std::sqrt(std::max(0.0, body.thigh * body.thigh - a * a));
      const glm::dvec3 fwd = glm::normalize(glm::dvec3(1, 0, 0) - e.x * e);
      const glm::dvec3 knee = hip + a * e + h * fwd;
      const glm::dvec3 top = hip + glm::dvec3(0, 0, 0.04 * s);
      const double rt = 0.075 * s * bw, rk = 0.052 * s * bw, ra = 0.042 * s * bw;
      bt.begin();
      add_tube(bt, rings_along({top, knee, ankle}, {{rt, rt}, {rk, rk}, {ra, ra}}, 2),
               glm::dvec3(0, 1, 0), 12);
      // Foot: ellipsoid ahead of and below the ankle; its bottom pole on the floor when flat.
      const double rz = 0.04 * s;
      const glm::dmat3 rot = rot_y(feet[leg].pitch);
      const glm::dvec3 offset(0.05 * s, 0, -(body.ankle_h - rz));
      bs.begin();
      add_ellipsoid(bs, ankle + rot * offset, rot, glm::dvec3(0.125 * s, 0.045 * s * bw, rz), 12,
                    6);
    }
  }

  // ---- tag_torso: at the hip joint line, leaning forward for run.
  TagFrame tag_torso{glm::vec3(pelvis), quat_from_ypr(0.0, g.lean, 0.0)};
  m.legs.tags.push_back(tag_torso);

  // ---- torso part (frame of tag_torso)
  {
    Surface& shirt = m.torso.surfaces[0];
    Surface& hands = m.torso.surfaces[1];
    SurfaceBuilder bsh(shirt, first, pp.mesh_detail), bh(hands, first, pp.mesh_detail);
    const double breath = 1.0 + (idle ? 0.015 * det::sin(2 * kPi * phase) : 0.0);
    const std::vector<std::array<double, 3>> prof = {
        {-0.04, 0.15, 0.11}, {0.08, 0.145, 0.10}, {0.22, 0.13, 0.095}, {0.38, 0.165, 0.11},
        {0.49, 0.185, 0.10}, {0.55, 0.11, 0.08},  {0.60, 0.05, 0.05}};
    std::vector<Ring> rings;
    for (std::size_t i = 0; i < prof.size(); ++i) {
      const double br = (i == 3 || i == 4) ? breath : 1.0;
      rings.push_back(
          {glm::dvec3(0, 0, prof[i][0] * s), prof[i][1] * s * bw * br, prof[i][2] * s * br});
    }
    bsh.begin();
    add_tube(bsh, rings, glm::dvec3(0, 1, 0), 16);
    for (int arm = 0; arm < 2; ++arm) {
      const double side = arm == 0 ? 1.0 : -1.0;
      // Arms swing opposite to the leg on the same side (the left leg is ahead at phase 0).
      const double fwd = -side * g.arm_swing * det::cos(2 * kPi * phase);
      const double flex = g.elbow + (fwd > 0 ? 0.2 * fwd : 0.0);
      constexpr double kAbduct = 0.08;  // radians the arms hang out from the body
      const glm::dvec3 shoulder(0, side * 0.17 * s * bw, 0.50 * s);
      const glm::dvec3 d1 =
          glm::normalize(glm::dvec3(det::sin(fwd), side * kAbduct, -det::cos(fwd)));
      const glm::dvec3 elbow = shoulder + 0.29 * s * d1;
      const glm::dvec3 d2 =
          glm::normalize(glm::dvec3(det::sin(fwd + flex), side * kAbduct, -det::cos(fwd + flex)));
      const glm::dvec3 wrist = elbow + 0.25 * s * d2;
      const double r0 = 0.05 * s * bw, r1 = 0.04 * s * bw, r2 = 0.032 * s * bw;
      bsh.begin();
      add_tube(bsh,
               rings_along({shoulder + 0.03 * s * glm::dvec3(0, 0, 1), elbow, wrist},
                           {{r0, r0}, {r1, r1}, {r2, r2}}, 2),
               glm::dvec3(0, 1, 0), 10);
      bh.begin();
      add_ellipsoid(bh, wrist + 0.075 * s * d2, axes_from_z(d2, glm::dvec3(1, 0, 0)),
                    glm::dvec3(0.03 * s, 0.02 * s, 0.085 * s), 8, 6);
    }
  }
  TagFrame tag_head{glm::vec3(0.0f, 0.0f, float(0.585 * s)), quat_from_ypr(0.0, -g.lean, 0.0)};
  m.torso.tags.push_back(tag_head);

  // ---- head part (frame of tag_head), one frame only.
  if (first && cls == AnimClass::Idle) {
    Surface& skin = m.head.surfaces[0];
    Surface& hair = m.head.surfaces[1];
    SurfaceBuilder bk(skin, true, pp.mesh_detail), bhair(hair, true, pp.mesh_detail);
    const double rn = 0.05 * s * bw;
    bk.begin();
    add_tube(bk,
             rings_along({glm::dvec3(0, 0, -0.05 * s), glm::dvec3(0.005 * s, 0, 0.08 * s)},
                         {{rn, rn * 0.95}, {rn * 0.9, rn * 0.85}}, 1),
             glm::dvec3(0, 1, 0), 12);
    bk.begin();
    add_ellipsoid(bk, glm::dvec3(0.015 * s, 0, 0.15 * s), glm::dmat3(1.0),
                  glm::dvec3(0.095 * s, 0.078 * s, 0.11 * s), 20, 12);
    bk.begin();
    add_ellipsoid(bk, glm::dvec3(0.105 * s, 0, 0.14 * s), glm::dmat3(1.0),
                  glm::dvec3(0.025 * s, 0.016 * s, 0.03 * s), 8, 4);
    const double hv = pp.hair_volume;
    bhair.begin();
    add_ellipsoid(bhair, glm::dvec3(-0.012 * s, 0, 0.168 * s), glm::dmat3(1.0),
                  glm::dvec3(0.09 * s * hv, 0.083 * s * hv, 0.1 * s * hv), 20, 10);
  }
}

}  // namespace

PersonParams draw_person_params(std::uint64_t seed, std::uint64_t person_id) {
  RandomStream rs(seed, person_id, StreamPurpose::PersonParams);
  PersonParams p;
  p.height = std::clamp(1.72 + 0.08 * rs.normal(), 1.50, 1.95);
  p.build = rs.uniform(0.85, 1.20);
  // Skin tones: a blend between a light and a dark linear albedo.
  const float tone = float(rs.uniform());
  p.skin = glm::mix(glm::vec3(0.72f, 0.52f, 0.42f), glm::vec3(0.16f, 0.09f, 0.06f), tone);
  static constexpr glm::vec3 kHair[] = {{0.02f, 0.015f, 0.01f},
                                        {0.12f, 0.06f, 0.02f},
                                        {0.45f, 0.30f, 0.12f},
                                        {0.35f, 0.35f, 0.35f},
                                        {0.30f, 0.08f, 0.03f}};
  p.hair = kHair[rs.next_u64() % 5];
  auto colour = [&](double lo, double hi) {
    // One draw per statement: a call's arguments are evaluated in no specified order (g++
    // right to left, clang left to right). Blue, green, red is the order g++ drew them in,
    // which the golden references hold.
    const float b = float(rs.uniform(lo, hi));
    const float g = float(rs.uniform(lo, hi));
    const float r = float(rs.uniform(lo, hi));
    return glm::vec3(r, g, b);
  };
  p.shirt = colour(0.03, 0.8);
  p.trousers = colour(0.02, 0.35);
  p.shoes = colour(0.01, 0.12);
  p.hair_volume = rs.uniform(0.9, 1.15);
  return p;
}

CharacterModel build_procedural_person(const PersonParams& pp) {
  if (!(pp.mesh_detail >= 0.25 && pp.mesh_detail <= 4.0))
    throw Error("PersonParams: mesh_detail must be in [0.25, 4].");
  if (!(pp.height >= 1.0 && pp.height <= 2.5) || !(pp.build >= 0.5 && pp.build <= 2.0) ||
      !(pp.hair_volume >= 0.5 && pp.hair_volume <= 2.0))
    throw Error("PersonParams: height in [1, 2.5] m, build and hair_volume in [0.5, 2] required.");
  CharacterModel m;
  m.name = "<procedural person>";
  Body body;
  body.s = pp.height / 1.75;
  body.b = pp.build;
  body.ankle_h = 0.075 * body.s;
  body.thigh = 0.43 * body.s;
  body.shin = 0.43 * body.s;
  body.hip_stand = body.ankle_h + 0.975 * (body.thigh + body.shin);
  body.hip_w = 0.085 * body.s * body.b;

  m.materials = {Material{pp.skin}, Material{pp.hair}, Material{pp.shirt}, Material{pp.trousers},
                 Material{pp.shoes}};
  m.legs.name = "legs";
  m.torso.name = "torso";
  m.head.name = "head";
  auto surface = [](const char* name, int material) {
    Surface s;
    s.name = name;
    s.material = material;
    return s;
  };
  m.legs.surfaces = {surface("trousers", 3), surface("shoes", 4)};
  m.torso.surfaces = {surface("shirt", 2), surface("hands", 0)};
  m.head.surfaces = {surface("skin", 0), surface("hair", 1)};
  m.legs.tag_names = {"tag_torso"};
  m.torso.tag_names = {"tag_head"};
  m.head.tag_names = {};
  m.tag_torso = 0;
  m.tag_head = 0;

  constexpr int K = kProceduralFramesPerCycle;
  bool first = true;
  for (int c = 0; c < kAnimClassCount; ++c) {
    const AnimClass cls = AnimClass(c);
    for (int k = 0; k < K; ++k) {
      build_frame(m, pp, body, cls, double(k) / K, first);
      first = false;
    }
    const Gait g = gait_for(cls);
    ClassAnimation& ca = m.classes[c];
    ca.legs = {c * K, K, 0.0};
    ca.torso = {c * K, K, 0.0};
    ca.cycle_distance = g.cycle * body.s;
    ca.idle_period = 4.0;
    ca.motion_yaw = g.motion_yaw;
  }
  m.legs.frame_count = kAnimClassCount * K;
  m.torso.frame_count = kAnimClassCount * K;
  m.head.frame_count = 1;
  for (Part* p : {&m.legs, &m.torso, &m.head})
    for (Surface& s : p->surfaces) s.vertex_count = s.positions.size() / p->frame_count;
  // Feet: the shoes surface holds the left then the right foot, equal vertex counts.
  const std::uint32_t half = std::uint32_t(m.legs.surfaces[1].vertex_count / 2);
  m.feet = {FootMarker{1, 0, half}, FootMarker{1, half, half}};
  // Standing height: top of the hair over the idle pose.
  m.height = double(m.legs.tags[0].origin.z) + double(m.torso.tags[0].origin.z);
  float top = 0;
  for (const Surface& s : m.head.surfaces)
    for (const glm::vec3& p : s.positions) top = std::max(top, p.z);
  m.height += top;
  validate_model(m);
  return m;
}

}  // namespace synmov
