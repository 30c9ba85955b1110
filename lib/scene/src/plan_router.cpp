// Shortest routes of a body disc on the floor plan (visibility graph of the obstacles' pushed-out
// corners) and the placed people's tracks built on them.
#include "synmov/scene/plan_router.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "synmov/base/detmath.h"
#include "synmov/base/error.h"
#include "synmov/base/geometry2d.h"
#include "synmov/scene/plan_layout.h"

namespace synmov {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Obstacles farther than this beyond the radius do not matter to a clearance test, metres.
constexpr double kClearanceRange = 1.0;
// Bisection of free_run stops when the bracket is this narrow, metres.
constexpr double kFreeRunTolerance = 1e-9;
// The most route nodes (obstacle corners) a plan may have: the visibility graph costs N^2
// segment tests to build.
constexpr std::size_t kMaxRouteNodes = 1024;

std::string fmt(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string fmt(const glm::dvec2& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.6g, %.6g)", p.x, p.y);
  return buf;
}

double heading_of(glm::dvec2 d) {
  return det::atan2(d.y, d.x);
}

}  // namespace

PlanRouter::PlanRouter(const Scene& scene, double radius, double corner_margin)
    : scene_(&scene), radius_(radius), obstacles_(ObstacleMap::from_scene(scene)) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw Error("plan router: radius must be finite and > 0 metres");
  if (!(corner_margin >= kRouteCornerMargin) || !std::isfinite(corner_margin))
    throw Error("plan router: corner margin must be finite and >= 0.02 metres");
  // Close the exterior door openings: a box of wall thickness just beyond each (outside the
  // wall's outer face, one thickness wider than the opening on each side), so the opening
  // itself stays walkable (a visitor coming in stands there) but nobody routed leaves.
  const PlanLayout layout = plan_layout(scene);
  const double t = scene.plan.wall_thickness;
  for (std::size_t i = 0; i < layout.doors.size(); ++i) {
    const DoorOpening& d = layout.doors[i];
    if (!d.exterior) continue;
    const glm::dvec2 c = scene.plan.doors[i].at - d.inward * t;
    const double half = 0.5 * d.width + t;
    obstacles_.add_wall(c - d.u * half, c + d.u * half, t,
                        "exterior door " + scene.plan.doors[i].id, false);
  }
  obstacles_.finalize();
  // Nodes: each convex obstacle corner pushed out along its bisector to distance
  // radius + margin from both of its edges; kept where a body may stand.
  const double reach = radius_ + corner_margin;
  for (const Obstacle& o : obstacles_.obstacles()) {
    const std::size_t n = o.polygon.size();
    for (std::size_t i = 0; i < n; ++i) {
      const glm::dvec2 prev = o.polygon[(i + n - 1) % n], v = o.polygon[i],
                       next = o.polygon[(i + 1) % n];
      // Outward normals of a counter-clockwise polygon's edges are right of their direction.
      const glm::dvec2 e1 = glm::normalize(v - prev), e2 = glm::normalize(next - v);
      const glm::dvec2 n1(e1.y, -e1.x), n2(e2.y, -e2.x);
      const glm::dvec2 sum = n1 + n2;
      if (!(glm::length(sum) > 1e-9)) continue;
      const glm::dvec2 b = glm::normalize(sum);
      const double c = glm::dot(b, n1);
      if (!(c > 1e-6)) continue;
      const glm::dvec2 p = v + b * (reach / c);
      if (standable(p) && clearance(p) >= radius_ + 0.5 * corner_margin) nodes_.push_back(p);
    }
  }
  if (nodes_.size() > kMaxRouteNodes)
    throw SceneError(scene.source, "/floor_plan",
                     "the plan has " + std::to_string(nodes_.size()) +
                         " obstacle corners to route people around; the limit is " +
                         std::to_string(kMaxRouteNodes));
  adjacent_.resize(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    for (std::size_t j = i + 1; j < nodes_.size(); ++j)
      if (segment_clear(nodes_[i], nodes_[j])) {
        adjacent_[i].push_back(int(j));
        adjacent_[j].push_back(int(i));
      }
  for (auto& a : adjacent_) std::sort(a.begin(), a.end());
}

double PlanRouter::clearance(glm::dvec2 p) const {
  return obstacles_.clearance(p, radius_ + kClearanceRange);
}

bool PlanRouter::standable(glm::dvec2 p) const {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return false;
  bool inside = false;
  for (const Room& r : scene_->plan.rooms) inside = inside || geo::point_in_polygon(p, r.polygon);
  return inside && clearance(p) >= radius_;
}

bool PlanRouter::segment_clear(glm::dvec2 a, glm::dvec2 b) const {
  return obstacles_.segment_clearance(a, b, radius_ + kClearanceRange) >= radius_;
}

std::vector<int> PlanRouter::visible_nodes(glm::dvec2 p) const {
  std::vector<int> out;
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    if (segment_clear(p, nodes_[i])) out.push_back(int(i));
  return out;
}

std::vector<glm::dvec2> PlanRouter::route(glm::dvec2 a, glm::dvec2 b) const {
  if (!standable(a) || !standable(b)) return {};
  if (segment_clear(a, b)) return {a, b};
  // Dijkstra over the nodes from a; b is reached from any node that sees it. Dense O(N^2):
  // N is a few hundred, and the lowest index wins ties, so the route is deterministic.
  const std::size_t n = nodes_.size();
  std::vector<double> dist(n, kInf), to_goal(n, kInf);
  std::vector<int> from(n, -1);
  std::vector<char> done(n, 0);
  for (int i : visible_nodes(a)) dist[std::size_t(i)] = glm::length(nodes_[std::size_t(i)] - a);
  for (int i : visible_nodes(b)) to_goal[std::size_t(i)] = glm::length(nodes_[std::size_t(i)] - b);
  double best = kInf;
  int last = -1;
  for (;;) {
    int u = -1;
    for (std::size_t i = 0; i < n; ++i)
      if (!done[i] && dist[i] < kInf && (u < 0 || dist[i] < dist[std::size_t(u)])) u = int(i);
    if (u < 0 || dist[std::size_t(u)] >= best) break;
    const std::size_t uu = std::size_t(u);
    done[uu] = 1;
    if (dist[uu] + to_goal[uu] < best) {
      best = dist[uu] + to_goal[uu];
      last = u;
    }
    for (int v : adjacent_[uu]) {
      const std::size_t vv = std::size_t(v);
      const double d = dist[uu] + glm::length(nodes_[vv] - nodes_[uu]);
      if (!done[vv] && d < dist[vv]) {
        dist[vv] = d;
        from[vv] = u;
      }
    }
  }
  if (last < 0) return {};
  std::vector<glm::dvec2> out{b};
  for (int k = last; k >= 0; k = from[std::size_t(k)]) out.push_back(nodes_[std::size_t(k)]);
  out.push_back(a);
  std::reverse(out.begin(), out.end());
  return out;
}

double PlanRouter::free_run(glm::dvec2 p, glm::dvec2 dir, double max_length) const {
  if (!standable(p) || !(max_length > 0.0)) return 0.0;
  if (segment_clear(p, p + dir * max_length)) return max_length;
  // Clearance along the ray only falls as the segment grows: bisect the last clear length.
  double lo = 0.0, hi = max_length;
  while (hi - lo > kFreeRunTolerance) {
    const double mid = 0.5 * (lo + hi);
    if (segment_clear(p, p + dir * mid))
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

TrackPose track_pose(const PersonTrack& track, double time) {
  TrackPose pose;
  pose.position = track.points.front();
  pose.heading = track.heading;
  const double length = track.length();
  if (!(track.speed > 0.0) || !(length > 0.0) || track.points.size() < 2) return pose;
  double s = track.speed * std::max(time, 0.0);
  bool backwards = false;
  bool standing = false;
  switch (track.repeat) {
    case RouteRepeat::Loop:
      s = std::fmod(s, length);
      break;
    case RouteRepeat::BackAndForth:
      s = std::fmod(s, 2.0 * length);
      if (s > length) {
        s = 2.0 * length - s;
        backwards = true;
      }
      break;
    case RouteRepeat::Once:
      if (s >= length) {
        s = length;
        standing = true;
      }
      break;
  }
  // Segment k holds s: along[k] <= s < along[k + 1] (the last one also holds its end).
  const auto it = std::upper_bound(track.along.begin(), track.along.end(), s);
  std::size_t k = std::size_t(std::max<std::ptrdiff_t>(it - track.along.begin() - 1, 0));
  k = std::min(k, track.points.size() - 2);
  const glm::dvec2 d = track.points[k + 1] - track.points[k];
  const double seg = track.along[k + 1] - track.along[k];
  const glm::dvec2 u = d / seg;
  pose.position = track.points[k] + u * (s - track.along[k]);
  if (standing) pose.position = track.points.back();
  const glm::dvec2 motion = backwards ? -u : u;
  if (!standing) pose.velocity = motion * track.speed;
  if (track.heading_from_motion) pose.heading = heading_of(motion);
  return pose;
}

std::vector<PersonTrack> person_tracks(const Scene& scene, const PlanRouter& router) {
  std::vector<PersonTrack> tracks;
  tracks.reserve(scene.people.size());
  for (std::size_t i = 0; i < scene.people.size(); ++i) {
    const PersonPlacement& p = scene.people[i];
    const std::string path = "/people/" + std::to_string(i);
    PersonTrack tr;
    tr.points = {p.at};
    tr.along = {0.0};
    tr.heading = p.heading;
    if (p.route.empty()) {
      // Straight on at the velocity until the clearance would be lost, then standing.
      tr.heading_from_motion = false;
      tr.repeat = RouteRepeat::Once;
      const double v = glm::length(p.velocity);
      if (v > 0.0) {
        const glm::dvec2 dir = p.velocity / v;
        const double run = router.free_run(p.at, dir, v * kMaxSceneSeconds);
        if (run > 0.0) {
          tr.points.push_back(p.at + dir * run);
          tr.along.push_back(glm::length(tr.points[1] - tr.points[0]));
          tr.speed = v;
        }
      }
      tracks.push_back(std::move(tr));
      continue;
    }
    tr.repeat = p.repeat;
    tr.speed = p.speed;
    std::vector<glm::dvec2> stops{p.at};
    stops.insert(stops.end(), p.route.begin(), p.route.end());
    if (!router.standable(p.at))
      throw SceneError(scene.source, path + "/at",
                       "person '" + p.id + "' at " + fmt(p.at) +
                           " cannot stand there: outside every room or closer than " +
                           fmt(router.radius()) + " m to a wall, pedestal or exterior door");
    for (std::size_t k = 0; k < p.route.size(); ++k) {
      const std::string wp = path + "/route/" + std::to_string(k);
      const glm::dvec2 w = p.route[k];
      if (!std::isfinite(w.x) || !std::isfinite(w.y))
        throw SceneError(scene.source, wp, "person '" + p.id + "': waypoint is not finite");
      if (!router.standable(w))
        throw SceneError(scene.source, wp,
                         "person '" + p.id + "': waypoint " + fmt(w) +
                             " is outside every room or closer than " + fmt(router.radius()) +
                             " m to a wall, pedestal or exterior door");
    }
    if (p.repeat == RouteRepeat::Loop) stops.push_back(p.at);
    for (std::size_t k = 0; k + 1 < stops.size(); ++k) {
      const std::vector<glm::dvec2> leg = router.route(stops[k], stops[k + 1]);
      if (leg.empty())
        throw SceneError(scene.source,
                         path + (k < p.route.size() ? "/route/" + std::to_string(k) : "/at"),
                         "person '" + p.id + "': no way from " + fmt(stops[k]) + " to " +
                             fmt(stops[k + 1]) + " on the floor plan keeps " +
                             fmt(router.radius()) + " m from the walls and pedestals");
      for (std::size_t m = 1; m < leg.size(); ++m) {
        const double d = glm::length(leg[m] - tr.points.back());
        if (!(d > 0.0)) continue;  // a repeated waypoint: no zero-length segment
        tr.points.push_back(leg[m]);
        tr.along.push_back(tr.along.back() + d);
      }
    }
    if (tr.points.size() >= 2) tr.heading = heading_of(tr.points[1] - tr.points[0]);
    tracks.push_back(std::move(tr));
  }
  return tracks;
}

}  // namespace synmov
