// Quaternion helpers and joint limits.
#include <algorithm>
#include <cmath>

#include "synmov/characters.h"

namespace synmov {

glm::quat slerp_shortest(const glm::quat& a, const glm::quat& b, float t) {
  // In double with det:: (not glm::slerp, whose float acos and sin are libm's): the shorter arc
  // (b negated when the dot product is negative), the angle from the 4D chord lengths (robust
  // for tiny and near-antipodal inputs, where acos(dot) loses all precision), and a linear blend
  // below kLinearAngle, where sin(angle) no longer divides accurately. The inputs of callers are
  // only unit to float precision, so renormalise (tests pin unit length).
  constexpr double kLinearAngle = 1e-9;  // radians
  const glm::dvec4 x(a.x, a.y, a.z, a.w), y(b.x, b.y, b.z, b.w);
  const glm::dvec4 z = glm::dot(x, y) < 0 ? -y : y;
  const double angle = 2.0 * det::atan2(glm::length(x - z), glm::length(x + z));
  const double u = double(t);
  glm::dvec4 q;
  if (angle < kLinearAngle) {
    q = x + u * (z - x);
  } else {
    q = (det::sin((1.0 - u) * angle) * x + det::sin(u * angle) * z) / det::sin(angle);
  }
  const double len = glm::length(q);
  SYNMOV_INVARIANT(std::isfinite(len) && len > 0.5, "slerp_result_unit");
  q /= len;
  return glm::quat(float(q.w), float(q.x), float(q.y), float(q.z));
}

double rotation_angle_between(const glm::quat& a, const glm::quat& b) {
  // Half-angle from the 4D chord lengths: robust for tiny and near-antipodal inputs, where
  // acos(dot) loses all precision.
  const glm::dvec4 qa(a.x, a.y, a.z, a.w), qb(b.x, b.y, b.z, b.w);
  const double d = glm::dot(qa, qb);
  const glm::dvec4 qb_near = d < 0 ? -qb : qb;
  const double half = 2.0 * det::atan2(glm::length(qa - qb_near), glm::length(qa + qb_near));
  return std::clamp(2.0 * half, 0.0, 3.14159265358979323846);
}

namespace {
// glm::angleAxis with det:: sine and cosine: rotation by `angle` (radians) about a unit axis.
glm::dquat axis_rotation(double angle, const glm::dvec3& axis) {
  double s, c;
  det::sincos(0.5 * angle, s, c);
  return glm::dquat(c, axis * s);
}
}  // namespace

glm::quat quat_from_ypr(double yaw, double pitch, double roll) {
  const glm::dquat qz = axis_rotation(yaw, glm::dvec3(0, 0, 1));
  const glm::dquat qy = axis_rotation(pitch, glm::dvec3(0, 1, 0));
  const glm::dquat qx = axis_rotation(roll, glm::dvec3(1, 0, 0));
  return glm::quat(glm::normalize(qz * qy * qx));
}

glm::dvec3 ypr_from_quat(const glm::quat& qf) {
  // R = Rz(y) Ry(p) Rx(r): R20 = -sin p, R10/R00 = tan y, R21/R22 = tan r.
  const glm::dmat3 m = glm::mat3_cast(glm::normalize(glm::dquat(qf)));
  // glm is column-major: m[col][row].
  const double r20 = m[0][2], r00 = m[0][0], r10 = m[0][1], r21 = m[1][2], r22 = m[2][2];
  const double pitch = det::asin(std::clamp(-r20, -1.0, 1.0));
  double yaw, roll;
  // Gimbal lock guard: cos(pitch) below this is treated as 0 (pitch = +-90 deg).
  constexpr double kGimbalCos = 1e-9;
  if (std::sqrt(r00 * r00 + r10 * r10) > kGimbalCos) {
    yaw = det::atan2(r10, r00);
    roll = det::atan2(r21, r22);
  } else {
    // All rotation about z; put it in yaw.
    const double r01 = m[1][0], r11 = m[1][1];
    yaw = det::atan2(-r01, r11);
    roll = 0.0;
  }
  return {yaw, pitch, roll};
}

glm::quat JointLimits::clamp(const glm::quat& q) const {
  const glm::dvec3 e = ypr_from_quat(q);
  return quat_from_ypr(std::clamp(e.x, yaw_min, yaw_max), std::clamp(e.y, pitch_min, pitch_max),
                       std::clamp(e.z, roll_min, roll_max));
}

bool JointLimits::contains(const glm::quat& q, double tolerance) const {
  const glm::dvec3 e = ypr_from_quat(q);
  return e.x >= yaw_min - tolerance && e.x <= yaw_max + tolerance && e.y >= pitch_min - tolerance &&
         e.y <= pitch_max + tolerance && e.z >= roll_min - tolerance && e.z <= roll_max + tolerance;
}

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}

JointLimits default_torso_limits() {
  return {-50 * kDeg, 50 * kDeg, -15 * kDeg, 30 * kDeg, -15 * kDeg, 15 * kDeg};
}
JointLimits default_head_limits() {
  return {-70 * kDeg, 70 * kDeg, -40 * kDeg, 50 * kDeg, -20 * kDeg, 20 * kDeg};
}

}  // namespace synmov
