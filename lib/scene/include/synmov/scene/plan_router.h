// synmov scene: shortest routes of a body disc on the floor plan, and the tracks of the scene's
// placed people built on them (issue 17: placed people never walk through walls).
//
// The free space is the building's rooms minus the obstacles of ObstacleMap::from_scene (walls
// with their door openings, pedestals) and minus a box just outside each exterior door opening,
// which the router closes that way: a routed person stays inside. A route is a polyline whose every
// point keeps a clearance of at least the body radius from every obstacle (the same guarantee as
// the crowd's swept wall check). Routes are exact shortest paths in the visibility graph of the
// obstacles' corners pushed out by radius + kRouteCornerMargin, so they bend only near convex
// corners and pass doors through their middle part. Deterministic: ties go to the lower node index.
// Metres, world x-y plane.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "synmov/scene/model.h"
#include "synmov/scene/obstacle_map.h"

namespace synmov {

/// Body radius of a placed (or driven) person, metres: the crowd's default body disc, and the
/// distance from a wall face that validation asks of a placement.
inline constexpr double kPlacedPersonRadius = 0.25;
/// Route nodes sit this much farther from their corner than the body radius, metres: enough
/// to keep the polyline's segments clear of the corner after rounding, small against a door.
inline constexpr double kRouteCornerMargin = 0.02;

class PlanRouter {
 public:
  /// The router of `scene`'s plan (a validated plan) for a disc of radius `radius` (> 0, m),
  /// its route nodes `corner_margin` (>= kRouteCornerMargin, m) beyond the radius from their
  /// corners (a larger margin keeps routes off the corners where the crowd's wall avoidance
  /// pushes, but may leave passages narrower than 2 (radius + margin) without a route).
  /// Cost: O(N^2) segment tests for N obstacle corners (a few ms for the built-in museum).
  PlanRouter(const Scene& scene, double radius, double corner_margin = kRouteCornerMargin);

  double radius() const { return radius_; }
  /// Walls, pedestals and the closed exterior door openings.
  const ObstacleMap& obstacles() const { return obstacles_; }
  /// Distance from p to the nearest obstacle, metres (0 inside one; large far from all).
  double clearance(glm::dvec2 p) const;
  /// Inside a room and at least the radius from every obstacle: a body may stand at p.
  bool standable(glm::dvec2 p) const;
  /// Whether a body moving straight from a to b keeps at least the radius from every obstacle.
  bool segment_clear(glm::dvec2 a, glm::dvec2 b) const;
  /// The shortest route from a to b: a polyline starting at a and ending at b, every segment
  /// segment_clear. Empty when a or b is not standable or no route joins them.
  std::vector<glm::dvec2> route(glm::dvec2 a, glm::dvec2 b) const;
  /// How far a body at p can move along unit direction `dir` keeping its clearance (0 when p is
  /// not standable), metres, at most `max_length` (>= 0): the largest s found by bisection to
  /// 1e-9 m with segment_clear(p, p + s dir).
  double free_run(glm::dvec2 p, glm::dvec2 dir, double max_length) const;

 private:
  std::vector<int> visible_nodes(glm::dvec2 p) const;
  const Scene* scene_;
  double radius_;
  ObstacleMap obstacles_;
  std::vector<glm::dvec2> nodes_;
  std::vector<std::vector<int>> adjacent_;  ///< per node, the nodes it sees, ascending
};

/// A placed person's motion for all time: a polyline walked at a constant speed from its first
/// point (time 0), then repeated as `repeat` says. One point (or speed 0): standing.
struct PersonTrack {
  std::vector<glm::dvec2> points;  ///< >= 1, metres
  std::vector<double> along;       ///< arc length at each point, metres (along[0] = 0)
  double speed = 0.0;              ///< m/s, >= 0
  RouteRepeat repeat = RouteRepeat::Once;
  /// Heading while standing before any leg is walked, and always when `heading_from_motion` is
  /// false (a placement with a velocity keeps the heading its file gives).
  double heading = 0.0;
  bool heading_from_motion = true;
  double length() const { return along.empty() ? 0.0 : along.back(); }
};

/// Where a track puts its person at time t (seconds, >= 0).
struct TrackPose {
  glm::dvec2 position{0.0};  ///< metres
  glm::dvec2 velocity{0.0};  ///< m/s; zero while standing
  double heading = 0.0;      ///< radians about +z
};
TrackPose track_pose(const PersonTrack& track, double time);

/// The track of every placement of `scene` (validated), in scene order, on `router`'s plan
/// (radius kPlacedPersonRadius):
///  - no velocity and no route: standing at `at` with its heading;
///  - a velocity: straight from `at` along it at its speed until the body would come closer than
///    its radius to an obstacle (free_run), then standing there for good, the file's heading
///    throughout;
///  - a route: the legs at -> route[0] -> ... -> route[n-1] (and back to `at` for Loop), each
///    routed by `router`, walked at `speed`, heading along the motion.
/// Throws SceneError naming the scene file, "/people/<i>/route/<k>" and the person's id when a
/// waypoint is not finite, outside every room, closer than the radius to an obstacle, or not
/// reachable from the point before it.
std::vector<PersonTrack> person_tracks(const Scene& scene, const PlanRouter& router);

}  // namespace synmov
