// synmov base: the one 2-D geometry kit (points, segments, polygons in the world x-y plane,
// metres, double precision). Scene validation, static geometry, fields/ and crowd/ all use it.
// Every function is inline (the crowd calls several per agent per substep), pure, and written
// with a fixed order of IEEE operations (no FMA: -ffp-contract=off), so a result that reaches an
// output is the same bits on every CPU. Changing the order of operations in a function here
// moves output hashes.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <glm/glm.hpp>
#include <limits>
#include <vector>

namespace synmov::geo {

/// Twice the signed area of triangle (a, b, c): > 0 when counter-clockwise. Exact sign only up
/// to double rounding; callers use named tolerances where that matters.
inline double orient(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

inline double dot(const glm::dvec2& a, const glm::dvec2& b) {
  return a.x * b.x + a.y * b.y;
}
/// z component of the 3-D cross product: > 0 when b is counter-clockwise from a.
inline double cross(const glm::dvec2& a, const glm::dvec2& b) {
  return a.x * b.y - a.y * b.x;
}
inline double length(const glm::dvec2& a) {
  return std::sqrt(a.x * a.x + a.y * a.y);
}
/// a turned 90 degrees counter-clockwise.
inline glm::dvec2 left_of(const glm::dvec2& a) {
  return {-a.y, a.x};
}

/// Closest point of the closed segment [a, b] to p; `t` (optional) receives its parameter in
/// [0, 1]. A degenerate segment (a == b, or a length that is not a positive number) gives a.
inline glm::dvec2 closest_on_segment(const glm::dvec2& p, const glm::dvec2& a, const glm::dvec2& b,
                                     double* t = nullptr) {
  const glm::dvec2 ab = b - a;
  const double l2 = dot(ab, ab);
  if (!(l2 > 0)) {
    if (t) *t = 0.0;
    return a;
  }
  const double s = std::clamp(dot(p - a, ab) / l2, 0.0, 1.0);
  if (t) *t = s;
  return a + ab * s;
}

/// Euclidean distance from p to the closed segment [a, b], metres; NaN when p is not finite.
/// `t` (optional) receives the parameter of the closest point, in [0, 1].
inline double point_segment_distance(const glm::dvec2& p, const glm::dvec2& a, const glm::dvec2& b,
                                     double* t = nullptr) {
  return length(p - closest_on_segment(p, a, b, t));
}

/// Signed position of the projection of p on the line a->b, metres from a along the unit
/// direction (negative before a, beyond |b - a| past b); 0 for a degenerate segment.
inline double along(const glm::dvec2& p, const glm::dvec2& a, const glm::dvec2& b) {
  const glm::dvec2 d = b - a;
  const double len = length(d);
  return len > 0.0 ? dot(p - a, d) / len : 0.0;
}

/// True when the closed segments [a, b] and [c, d] share at least one point (orientation
/// signs, touching and collinear overlap included). A NaN orientation counts as no contact.
inline bool segments_intersect(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c,
                               const glm::dvec2& d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d);
  const double o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
    return true;
  auto on = [](const glm::dvec2& p, const glm::dvec2& q, const glm::dvec2& r) {
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y &&
           r.y <= std::max(p.y, q.y);
  };
  if (o1 == 0 && on(a, b, c)) return true;
  if (o2 == 0 && on(a, b, d)) return true;
  if (o3 == 0 && on(c, d, a)) return true;
  if (o4 == 0 && on(c, d, b)) return true;
  return false;
}

/// Proper crossing of segments [a, b] and [c, d]: each strictly separates the other's ends
/// (touching and collinear overlap do not count).
inline bool segments_cross(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c,
                           const glm::dvec2& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

/// Distance between two closed segments (0 when they intersect), metres. Symmetric: the same
/// bits for (a, b, c, d) and (c, d, a, b).
inline double segment_segment_distance(const glm::dvec2& a, const glm::dvec2& b,
                                       const glm::dvec2& c, const glm::dvec2& d) {
  if (segments_intersect(a, b, c, d)) return 0.0;
  return std::min(std::min(point_segment_distance(a, c, d), point_segment_distance(b, c, d)),
                  std::min(point_segment_distance(c, a, b), point_segment_distance(d, a, b)));
}

/// Signed area of a polygon, square metres, > 0 when counter-clockwise: the triangle fan about
/// vertex 0 (the same terms a fan triangulation sums).
inline double signed_area(const std::vector<glm::dvec2>& poly) {
  double twice = 0.0;
  for (std::size_t i = 1; i + 1 < poly.size(); ++i) twice += orient(poly[0], poly[i], poly[i + 1]);
  return 0.5 * twice;
}

/// Even-odd point in polygon with the half-open crossing rule (an edge counts when exactly one
/// end has y <= p.y), so a point on a boundary shared by two polygons is in exactly one of
/// them. False for a NaN point.
inline bool point_in_polygon(const glm::dvec2& p, const std::vector<glm::dvec2>& poly) {
  bool in = false;
  const std::size_t n = poly.size();
  for (std::size_t k = 0, l = n - 1; k < n; l = k++) {
    const glm::dvec2 a = poly[l], b = poly[k];
    if ((a.y <= p.y) != (b.y <= p.y)) {
      const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (p.x < x) in = !in;
    }
  }
  return in;
}

/// Distance from p to the boundary of a polygon (inside or out), metres; +inf for no vertices.
inline double distance_to_boundary(const glm::dvec2& p, const std::vector<glm::dvec2>& poly) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i)
    d = std::min(d, point_segment_distance(p, poly[i], poly[(i + 1) % poly.size()]));
  return d;
}

/// p inside or on a counter-clockwise convex polygon. Rejects only on a failed comparison, so a
/// NaN point counts as inside (the crowd never holds one; validation refuses NaN input).
inline bool inside_convex(const glm::dvec2& p, const std::vector<glm::dvec2>& poly) {
  for (std::size_t i = 0; i < poly.size(); ++i)
    if (orient(poly[i], poly[(i + 1) % poly.size()], p) < 0) return false;
  return true;
}

/// p inside the closed counter-clockwise convex polygon grown by `margin` metres along every
/// edge normal (margin < 0 shrinks it); zero-length edges are skipped.
inline bool inside_convex_grown(const glm::dvec2& p, const std::vector<glm::dvec2>& poly,
                                double margin) {
  const std::size_t n = poly.size();
  for (std::size_t k = 0; k < n; ++k) {
    const glm::dvec2 a = poly[k], b = poly[(k + 1) % n];
    const glm::dvec2 e = b - a;
    const double l = length(e);
    if (l <= 0) continue;
    if (cross(e, p - a) / l < -margin) return false;
  }
  return true;
}

/// Distance from p to a counter-clockwise convex polygon, 0 inside.
inline double point_convex_distance(const glm::dvec2& p, const std::vector<glm::dvec2>& poly) {
  if (inside_convex(p, poly)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i)
    best = std::min(best, point_segment_distance(p, poly[i], poly[(i + 1) % poly.size()]));
  return best;
}

/// Closest point of a counter-clockwise convex polygon to p (p itself when inside).
inline glm::dvec2 closest_point_convex(const glm::dvec2& p, const std::vector<glm::dvec2>& poly) {
  if (inside_convex(p, poly)) return p;
  double best = std::numeric_limits<double>::infinity();
  glm::dvec2 q = p;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const glm::dvec2 c = closest_on_segment(p, poly[i], poly[(i + 1) % poly.size()]);
    const double d = length(p - c);
    if (d < best) {
      best = d;
      q = c;
    }
  }
  return q;
}

/// Distance from the closed segment [a, b] to a counter-clockwise convex polygon, 0 when they
/// meet (the segment crosses it or lies inside).
inline double segment_convex_distance(const glm::dvec2& a, const glm::dvec2& b,
                                      const std::vector<glm::dvec2>& poly) {
  if (inside_convex(a, poly) || inside_convex(b, poly)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    best = std::min(best, segment_segment_distance(a, b, poly[i], poly[(i + 1) % poly.size()]));
    if (best == 0) return 0.0;
  }
  return best;
}

/// True when the open segment (a, b) passes through the interior of the counter-clockwise
/// convex polygon shrunk by `margin` metres (Cyrus-Beck clipping): touching the boundary or
/// sliding along an edge does not count.
inline bool segment_hits_convex(const std::vector<glm::dvec2>& poly, const glm::dvec2& a,
                                const glm::dvec2& b, double margin) {
  // Below this a clipped parameter interval is empty (dimensionless, of the segment length).
  constexpr double kEmptyInterval = 1e-12;
  double t0 = 0.0, t1 = 1.0;
  const glm::dvec2 d = b - a;
  const std::size_t n = poly.size();
  for (std::size_t k = 0; k < n; ++k) {
    const glm::dvec2 p = poly[k], q = poly[(k + 1) % n];
    const glm::dvec2 e = q - p;
    const double l = length(e);
    if (l <= 0) continue;
    // Inside when cross(e, x - p) / l > margin.
    const double f0 = cross(e, a - p) / l - margin;
    const double fd = cross(e, d) / l;
    if (fd == 0.0) {
      if (f0 <= 0) return false;
      continue;
    }
    const double t = -f0 / fd;
    if (fd > 0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t1 - t0 <= kEmptyInterval) return false;
  }
  return t1 - t0 > kEmptyInterval;
}

/// Separating-axis test of two counter-clockwise convex polygons: true when their interiors
/// overlap by more than `margin` metres along every edge normal of both.
inline bool convex_overlap(const std::vector<glm::dvec2>& a, const std::vector<glm::dvec2>& b,
                           double margin) {
  auto separated = [margin](const std::vector<glm::dvec2>& p, const std::vector<glm::dvec2>& q) {
    for (std::size_t k = 0; k < p.size(); ++k) {
      const glm::dvec2 e = p[(k + 1) % p.size()] - p[k];
      const glm::dvec2 n(e.y, -e.x);  // outward for counter-clockwise
      const double l = length(n);
      if (l <= 0) continue;
      double pmax = -std::numeric_limits<double>::infinity();
      double qmin = std::numeric_limits<double>::infinity();
      for (const glm::dvec2& v : p) pmax = std::max(pmax, dot(v, n) / l);
      for (const glm::dvec2& v : q) qmin = std::min(qmin, dot(v, n) / l);
      if (qmin >= pmax - margin) return true;
    }
    return false;
  };
  return !separated(a, b) && !separated(b, a);
}

/// Rectangle in the frame centred at c with unit axis u and v = left_of(u): along u from u0 to
/// u1, along v from v0 to v1 (metres). Counter-clockwise: corners 0-1 run along +u at v0, 2-3
/// back along -u at v1.
inline std::vector<glm::dvec2> box(const glm::dvec2& c, const glm::dvec2& u, double u0, double u1,
                                   double v0, double v1) {
  const glm::dvec2 v(-u.y, u.x);
  return {c + u0 * u + v0 * v, c + u1 * u + v0 * v, c + u1 * u + v1 * v, c + u0 * u + v1 * v};
}

}  // namespace synmov::geo
