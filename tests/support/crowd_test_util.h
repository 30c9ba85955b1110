// Shared helpers of the crowd tests: synthetic worlds built from wall boxes, and an
// independent wall-crossing checker (its own orientation and distance code, not crowd's).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "synmov/crowd.h"

namespace crowd_test {

using synmov::crowd::CrowdCore;
using synmov::crowd::CrowdParams;
using synmov::crowd::ObstacleMap;

/// Axis-aligned boxes [x0, x1] x [y0, y1] as obstacles.
struct Box {
  double x0, y0, x1, y1;
};

inline std::shared_ptr<ObstacleMap> make_map(const std::vector<Box>& boxes) {
  auto m = std::make_shared<ObstacleMap>();
  int k = 0;
  for (const Box& b : boxes)
    m->add_polygon({{b.x0, b.y0}, {b.x1, b.y0}, {b.x1, b.y1}, {b.x0, b.y1}},
                   "box " + std::to_string(k++));
  m->finalize();
  return m;
}

/// A closed corridor [0, L] x [0, W] with walls 0.2 m thick outside it.
inline std::vector<Box> corridor(double L, double W) {
  const double t = 0.2;
  return {{-t, -t, L + t, 0}, {-t, W, L + t, W + t}, {-t, 0, 0, W}, {L, 0, L + t, W}};
}

/// Two rooms [0,10]x[0,10] and [10.2,20.2]x[0,10] split by a wall with a door of `door` metres
/// centred at y = 5; outer walls closed.
inline std::vector<Box> two_rooms(double door) {
  const double t = 0.2;
  std::vector<Box> b = {
      {-t, -t, 20.2 + t, 0}, {-t, 10, 20.2 + t, 10 + t}, {-t, 0, 0, 10}, {20.2, 0, 20.2 + t, 10}};
  b.push_back({10, 0, 10.2, 5 - door / 2});
  b.push_back({10, 5 + door / 2, 10.2, 10});
  return b;
}

// ---- independent exact checks (own code) ----

/// Liang-Barsky: does the closed segment (x0,y0)-(x1,y1) meet the closed box?
inline bool segment_meets_box(const Box& b, double x0, double y0, double x1, double y1) {
  double t0 = 0, t1 = 1;
  const double dx = x1 - x0, dy = y1 - y0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {x0 - b.x0, b.x1 - x0, y0 - b.y0, b.y1 - y0};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0) {
      if (q[k] < 0) return false;
    } else {
      const double t = q[k] / p[k];
      if (p[k] < 0)
        t0 = std::max(t0, t);
      else
        t1 = std::min(t1, t);
      if (t0 > t1) return false;
    }
  }
  return true;
}
inline double box_distance(const Box& b, double x, double y) {
  const double dx = std::max({b.x0 - x, 0.0, x - b.x1});
  const double dy = std::max({b.y0 - y, 0.0, y - b.y1});
  return std::sqrt(dx * dx + dy * dy);
}
inline double point_seg(double px, double py, double x0, double y0, double x1, double y1) {
  const double dx = x1 - x0, dy = y1 - y0, l2 = dx * dx + dy * dy;
  const double t = l2 > 0 ? std::clamp(((px - x0) * dx + (py - y0) * dy) / l2, 0.0, 1.0) : 0.0;
  return std::hypot(px - (x0 + t * dx), py - (y0 + t * dy));
}
/// Exact distance between a segment and a box: 0 when they meet, else attained at an end of
/// the segment or a corner of the box.
inline double segment_box_distance(const Box& b, double x0, double y0, double x1, double y1) {
  if (segment_meets_box(b, x0, y0, x1, y1)) return 0;
  double d = std::min(box_distance(b, x0, y0), box_distance(b, x1, y1));
  const double X[4] = {b.x0, b.x1, b.x1, b.x0}, Y[4] = {b.y0, b.y0, b.y1, b.y1};
  for (int k = 0; k < 4; ++k) d = std::min(d, point_seg(X[k], Y[k], x0, y0, x1, y1));
  return d;
}

/// Counts moves that cross a box or end closer than r - tol to one.
struct CrossingChecker {
  std::vector<Box> boxes;
  double r;
  double tol = 1e-9;  // metres: rounding allowance of the clearance check
  long crossings = 0, too_close = 0;
  double min_clearance = std::numeric_limits<double>::infinity();

  void check(double x0, double y0, double x1, double y1) {
    for (const Box& b : boxes) {
      if (segment_meets_box(b, x0, y0, x1, y1)) ++crossings;
      const double c = segment_box_distance(b, x0, y0, x1, y1);
      min_clearance = std::min(min_clearance, c);
      if (c < r - tol) ++too_close;
    }
  }
};

/// Per-step invariants over all agents: finite, caps, overlap.
struct StepChecker {
  long non_finite = 0, speed_over = 0, accel_over = 0;
  double max_overlap = 0;  // of 2 r, the largest (2r - distance) / (2r) seen
  double min_distance = std::numeric_limits<double>::infinity();

  void check(const CrowdCore& core, const std::vector<double>& vx0, const std::vector<double>& vy0,
             double dt) {
    const auto& a = core.agents();
    const auto& P = core.params();
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!core.active(i)) continue;
      if (!std::isfinite(a.x[i]) || !std::isfinite(a.y[i]) || !std::isfinite(a.vx[i]) ||
          !std::isfinite(a.vy[i]) || !std::isfinite(a.heading[i]))
        ++non_finite;
      if (std::hypot(a.vx[i], a.vy[i]) > P.max_speed * (1 + 1e-12)) ++speed_over;
      if (std::hypot(a.ax[i], a.ay[i]) > P.max_accel * (1 + 1e-12)) ++accel_over;
      // Velocity change of a step without wall contact is at most max_accel dt.
      if (!a.contact[i] && i < vx0.size() &&
          std::hypot(a.vx[i] - vx0[i], a.vy[i] - vy0[i]) > P.max_accel * dt * (1 + 1e-9))
        ++accel_over;
    }
    for (std::size_t i = 0; i < a.size(); ++i)
      for (std::size_t j = i + 1; j < a.size(); ++j) {
        if (!core.active(i) || !core.active(j)) continue;
        const double d = std::hypot(a.x[i] - a.x[j], a.y[i] - a.y[j]);
        min_distance = std::min(min_distance, d);
        max_overlap = std::max(max_overlap, (2 * P.radius - d) / (2 * P.radius));
      }
  }
};

/// A scripted leader walking a polyline at constant speed, then standing at its end.
struct LeaderPath {
  std::vector<glm::dvec2> points;
  double speed = 1.2;  // m/s
  std::size_t leg = 0;
  glm::dvec2 at{0.0};
  explicit LeaderPath(std::vector<glm::dvec2> pts, double v = 1.2)
      : points(std::move(pts)), speed(v), at(points.front()) {}
  bool standing() const { return leg + 1 >= points.size(); }
  void advance(double dt) {
    double left = speed * dt;
    while (!standing() && left > 0) {
      const glm::dvec2 d = points[leg + 1] - at;
      const double len = std::hypot(d.x, d.y);
      if (len <= left) {
        at = points[++leg];
        left -= len;
      } else {
        at += d * (left / len);
        left = 0;
      }
    }
  }
  void drive(CrowdCore& core, int group) const {
    synmov::crowd::GroupDrive d;
    d.leader = at;
    d.standing = standing();
    core.set_drive(group, d);
  }
};

/// Steps `core` `steps` times with both checkers.
inline void run_checked(CrowdCore& core, int steps, double dt, CrossingChecker* walls,
                        StepChecker* inv, int threads = 1) {
  for (int s = 0; s < steps; ++s) {
    const auto x0 = core.agents().x, y0 = core.agents().y;
    const auto vx0 = core.agents().vx, vy0 = core.agents().vy;
    core.step(dt, threads);
    const auto& a = core.agents();
    if (walls)
      for (std::size_t i = 0; i < a.size(); ++i) walls->check(x0[i], y0[i], a.x[i], a.y[i]);
    if (inv) inv->check(core, vx0, vy0, dt);
  }
}

}  // namespace crowd_test
