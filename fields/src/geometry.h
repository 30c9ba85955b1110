// Private angle helpers and tolerances of fields/. Points, segments and convex polygons are
// synmov/base/geometry2d.h (geo::), shared with lib and crowd/.
#pragma once

#include <cmath>
#include <limits>
#include <numbers>

#include "synmov/base/detmath.h"
#include "synmov/base/geometry2d.h"
#include "synmov/fields.h"

namespace synmov::fields::detail {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
/// Geometric tolerance in metres: points closer than this to a boundary count as on it.
constexpr double kGeomEps = 1e-9;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Angle in [0, 2 pi).
inline double wrap_angle(double a) {
  a = std::fmod(a, kTwoPi);
  if (a < 0) a += kTwoPi;
  if (a >= kTwoPi) a -= kTwoPi;
  return a;
}
inline glm::dvec2 dir(double a) {
  double s, c;
  det::sincos(a, s, c);
  return {c, s};
}

}  // namespace synmov::fields::detail
