// Character clients' people (issue 17): commands checked and logged with the frame they take
// effect at, driven visitors' pulls handed to the crowd, driven placed people walked on the
// plan's routes or through the swept clip, and released placed people walked back to their
// route. Everything here is state of World::People (checkpoint.cpp stores it).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "people.h"
#include "synmov/base/detmath.h"

namespace synmov {

namespace {

// Clipped moves of driven placed people stop this far outside their radius of an obstacle, m
// (the crowd's wall_epsilon).
constexpr double kDrivenWallEpsilon = 1e-3;
// Driven visitors' route nodes stand this far beyond the body radius from the corners they
// bend around, metres: a visitor hugging a door jamb is held back by the crowd's wall
// avoidance, one 0.2 m farther passes (a door narrower than about 0.9 m falls back to routes
// 2 cm off the corners).
constexpr double kVisitorCornerMargin = 0.2;
// A driven visitor moves on to the next waypoint of its route within this of the current one,
// metres (the crowd's trail_reach).
constexpr double kWaypointReach = 0.5;

std::string fmt(glm::dvec2 p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.6g, %.6g)", p.x, p.y);
  return buf;
}

[[noreturn]] void fail(const PersonCommand& c, const std::string& field, const std::string& what) {
  throw Error("person command for person " + std::to_string(c.id) + ": " + field + ": " + what);
}

double polyline_length(const std::vector<glm::dvec2>& path) {
  double s = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) s += glm::length(path[k] - path[k - 1]);
  return s;
}

// The point `s` metres along `path` (clamped to its ends) and the unit direction of the segment
// holding it (zero for a path of one point).
glm::dvec2 point_along(const std::vector<glm::dvec2>& path, double s, glm::dvec2& dir) {
  dir = glm::dvec2(0.0);
  for (std::size_t k = 1; k < path.size(); ++k) {
    const glm::dvec2 d = path[k] - path[k - 1];
    const double len = glm::length(d);
    if (!(len > 0.0)) continue;
    dir = d / len;
    if (s <= len) return path[k - 1] + dir * std::max(s, 0.0);
    s -= len;
  }
  return path.back();
}

DrivenPerson driven_from(const PersonCommand& c, bool visitor) {
  DrivenPerson d;
  d.visitor = visitor;
  d.kind = c.kind;
  d.target = c.target;
  d.has_joints = c.head_yaw || c.head_pitch || c.torso_yaw;
  d.torso_yaw = c.torso_yaw.value_or(0.0);
  d.head_yaw = c.head_yaw.value_or(0.0);
  d.head_pitch = c.head_pitch.value_or(0.0);
  return d;
}

}  // namespace

// Where a person is, and whether it is a visitor present: `placed_at` is the placed person's
// position, the visitors' come from the crowd's state.
struct PersonWhere {
  bool found = false, visitor = false;
  glm::dvec2 position{0.0};
};

template <class People, class PlacedAt>
PersonWhere where_is(const People& people, std::uint16_t id, std::size_t placed_first,
                     PlacedAt placed_at) {
  PersonWhere w;
  if (id >= placed_first && id - placed_first < people.animators.size()) {
    w.found = true;
    w.position = placed_at(std::size_t(id - placed_first));
    return w;
  }
#ifdef SYNMOV_WORLD_HAVE_CROWD
  if (people.crowd)
    for (const crowd::AgentView& v : people.crowd->agents())
      if (v.id == id) {
        w.found = w.visitor = true;
        w.position = v.position;
      }
#endif
  return w;
}

void World::check_command(const People& people, const PersonCommand& c) const {
  const std::size_t placed_first = scene_.placed_person_id(0);
  const std::size_t total = placed_first - 1 + scene_.people.size();
  if (c.id < 1 || c.id > total)
    fail(c, "id",
         "no person has id " + std::to_string(c.id) + " (ids are 1 to " + std::to_string(total) +
             ")");
  if (c.id < placed_first && !visitor_groups_simulated())
    fail(c, "id",
         "person " + std::to_string(c.id) +
             " is a visitor, and this build simulates no visitors (no crowd/)");
  const PersonWhere w = where_is(people, c.id, placed_first, [&](std::size_t i) {
    return glm::dvec2(placed_input(people, i, people.frame / scene_.fps).position);
  });
  if (!w.found)
    fail(c, "id",
         "visitor " + std::to_string(c.id) + " is not present at frame " +
             std::to_string(people.frame) + " (not entered yet, or left)");
  if (c.kind == PersonCommand::Kind::Release) return;
  const std::pair<const char*, std::optional<double>> angles[] = {
      {"head_yaw", c.head_yaw}, {"head_pitch", c.head_pitch}, {"torso_yaw", c.torso_yaw}};
  for (const auto& [name, v] : angles)
    if (v && !(std::isfinite(*v) && std::fabs(*v) <= kMaxCommandAngle))
      fail(c, name, "must be a finite angle within 2 pi radians");
  if (!std::isfinite(c.target.x) || !std::isfinite(c.target.y)) fail(c, "target", "is not finite");
  if (c.kind == PersonCommand::Kind::Velocity) {
    if (glm::length(c.target) > kMaxCommandSpeed)
      fail(c, "target",
           "speed " + std::to_string(glm::length(c.target)) + " m/s is above " +
               std::to_string(kMaxCommandSpeed) + " m/s");
    return;
  }
  const PlanRouter& router = *router_;
  if (!router.standable(c.target))
    fail(c, "target",
         "goal " + fmt(c.target) +
             " is off the floor plan (outside every room, or within 0.25 m of a "
             "wall, pedestal or exterior door)");
  if (!router.standable(w.position))
    fail(c, "target",
         "person " + std::to_string(c.id) + " at " + fmt(w.position) +
             " is not on the floor plan (entering or leaving) and cannot be routed");
  if (router.route(w.position, c.target).empty())
    fail(c, "target",
         "no way from " + fmt(w.position) + " to the goal " + fmt(c.target) +
             " keeps 0.25 m from the walls");
}

void World::make_routers() {
  if (!router_) router_ = std::make_unique<PlanRouter>(scene_, kPlacedPersonRadius);
  if (!visitor_router_)
    visitor_router_ =
        std::make_unique<PlanRouter>(scene_, kPlacedPersonRadius, kVisitorCornerMargin);
}

// A visitor's route: off the corners where it can be, else the placed people's route.
static std::vector<glm::dvec2> visitor_route(const PlanRouter& wide, const PlanRouter& plain,
                                             glm::dvec2 a, glm::dvec2 b) {
  std::vector<glm::dvec2> r = wide.route(a, b);
  return r.empty() ? plain.route(a, b) : r;
}

void World::command_person(const PersonCommand& command) {
  if (!options_.people) throw Error("person command: this World has no people");
  make_routers();
  if (!people_) people_ = start_people();
  check_command(*people_, command);
  const int at = people_->frame + 1;
  // After every command of the same or an earlier frame: the log stays sorted by frame.
  const auto it =
      std::upper_bound(commands_.begin(), commands_.end(), at,
                       [](int f, const std::pair<int, PersonCommand>& e) { return f < e.first; });
  commands_.insert(it, {at, command});
}

std::vector<std::uint16_t> World::driven_people() const {
  std::vector<std::uint16_t> out;
  if (people_)
    for (const auto& entry : people_->driven) out.push_back(entry.first);
  return out;
}

void World::apply_commands(People& people) const {
  const std::size_t placed_first = scene_.placed_person_id(0);
  for (const auto& [frame, c] : commands_) {
    if (frame != people.frame) continue;
    // Where the last frame (people.frame - 1) showed the person.
    const PersonWhere w = where_is(people, c.id, placed_first, [&](std::size_t i) {
      return glm::dvec2(placed_input(people, i, (people.frame - 1) / scene_.fps).position);
    });
    if (!w.found) continue;  // checked when given; a replay meets the same state
    const bool placed = c.id >= placed_first;
    if (c.kind == PersonCommand::Kind::Release) {
      if (!people.driven.erase(c.id)) continue;
      if (placed) {
        // Walk back (routed) to the point of the route the person left.
        PlacedOffRoute& o = people.placed[c.id - placed_first];
        const glm::dvec2 back_to = track_pose(tracks_[c.id - placed_first], o.left_at).position;
        o.back = router_->route(o.position, back_to);
        o.back_along = 0.0;
        if (o.back.empty()) o.back = {o.position};  // not routable: resumes where it stands
      }
#ifdef SYNMOV_WORLD_HAVE_CROWD
      else {
        people.crowd->set_visitor_drive(c.id, std::nullopt);
      }
#endif
      continue;
    }
    DrivenPerson d = driven_from(c, !placed);
    if (c.kind == PersonCommand::Kind::Goal)
      d.path = placed ? router_->route(w.position, c.target)
                      : visitor_route(*visitor_router_, *router_, w.position, c.target);
    if (d.kind == PersonCommand::Kind::Goal && d.path.empty()) continue;  // as checked
    if (placed) {
      PlacedOffRoute& o = people.placed[c.id - placed_first];
      if (!o.off) {
        // Leaves its route where the last frame showed it.
        const double time = (people.frame - 1) / scene_.fps;
        const TrackPose pose = track_pose(tracks_[c.id - placed_first], time - o.delay);
        o.off = true;
        o.left_at = time - o.delay;
        o.position = pose.position;
        o.velocity = pose.velocity;
        o.heading = pose.heading;
      }
      o.back.clear();
    }
    people.driven[c.id] = std::move(d);
  }
}

void World::drive_visitors(People& people) const {
#ifdef SYNMOV_WORLD_HAVE_CROWD
  if (!people.crowd) return;
  const crowd::CrowdParams& cp = people.crowd->core().params();
  // A velocity's pull target: position + v gamma / delta makes the pull's steady state v.
  const double lead = cp.damping / cp.leader_stiffness;
  for (const crowd::AgentView& v : people.crowd->agents()) {
    const auto it = people.driven.find(std::uint16_t(v.id));
    if (it == people.driven.end()) continue;
    DrivenPerson& d = it->second;
    crowd::VisitorDrive vd;
    if (d.kind == PersonCommand::Kind::Velocity) {
      vd.target = v.position + d.target * lead;
    } else {
      while (d.next + 1 < d.path.size() &&
             glm::length(d.path[d.next] - v.position) < kWaypointReach)
        ++d.next;
      // Pushed out of sight of its waypoint (people in the way): routed again from here.
      if (!router_->segment_clear(v.position, d.path[d.next])) {
        std::vector<glm::dvec2> again =
            visitor_route(*visitor_router_, *router_, v.position, d.target);
        if (!again.empty()) {
          d.path = std::move(again);
          d.next = 1;
        }
      }
      vd.target = d.path[d.next];
    }
    vd.has_joints = d.has_joints;
    vd.torso_yaw = d.torso_yaw;
    vd.head_yaw = d.head_yaw;
    vd.head_pitch = d.head_pitch;
    people.crowd->set_visitor_drive(v.id, vd);
  }
#else
  (void)people;
#endif
}

void World::advance_placed(People& people, std::size_t i, double dt) const {
  PlacedOffRoute& o = people.placed[i];
  if (!o.off) return;
  const std::uint16_t id = people.ids[i];
  const auto it = people.driven.find(id);
  const glm::dvec2 from = o.position;
  if (it != people.driven.end()) {
    DrivenPerson& d = it->second;
    if (d.kind == PersonCommand::Kind::Velocity) {
      // The swept clip of the crowd: never closer than the radius to an obstacle; a move into
      // a wall stops at it and slides along it.
      const ObstacleMap::Clip clip = router_->obstacles().clip_move(
          from, from + d.target * dt, kPlacedPersonRadius, kDrivenWallEpsilon);
      o.position = clip.position;
      if (glm::length(d.target) > 0.0) o.heading = det::atan2(d.target.y, d.target.x);
    } else {
      d.along = std::min(d.along + kDrivenWalkSpeed * dt, polyline_length(d.path));
      glm::dvec2 dir;
      o.position = point_along(d.path, d.along, dir);
      if (glm::length(o.position - from) > 0.0) o.heading = det::atan2(dir.y, dir.x);
    }
  } else {
    // Released: back along the routed path, then on along the route from where it was left.
    const double length = polyline_length(o.back);
    o.back_along = std::min(o.back_along + kDrivenWalkSpeed * dt, length);
    glm::dvec2 dir;
    o.position = point_along(o.back, o.back_along, dir);
    if (glm::length(o.position - from) > 0.0) o.heading = det::atan2(dir.y, dir.x);
    if (o.back_along >= length) {
      o.off = false;
      o.delay = people.frame / scene_.fps - o.left_at;
      o.back.clear();
      o.velocity = glm::dvec2(0.0);
      return;
    }
  }
  o.velocity = (o.position - from) / dt;
}

CharacterInput World::placed_input(const People& people, std::size_t i, double time) const {
  const PlacedOffRoute& o = people.placed[i];
  CharacterInput in;
  if (o.off) {
    in.position = glm::dvec3(o.position, 0.0);
    in.velocity = o.velocity;
    in.heading = o.heading;
  } else {
    const TrackPose pose = track_pose(tracks_[i], o.delay == 0.0 ? time : time - o.delay);
    in.position = glm::dvec3(pose.position, 0.0);
    in.velocity = pose.velocity;
    in.heading = pose.heading;
  }
  const auto it = people.driven.find(people.ids[i]);
  if (it != people.driven.end() && it->second.has_joints)
    in.joints =
        joints_from_body_angles(it->second.torso_yaw, it->second.head_yaw, it->second.head_pitch);
  return in;
}

}  // namespace synmov
