// Private: the people state a World steps forward (world.cpp) and checkpoints (checkpoint.cpp).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "synmov/characters.h"
#include "synmov/world.h"
#ifdef SYNMOV_WORLD_HAVE_CROWD
#include "synmov/crowd.h"
#endif

namespace synmov {

// A person a character client drives (driven.cpp): the command in force and its progress.
struct DrivenPerson {
  bool visitor = false;
  PersonCommand::Kind kind = PersonCommand::Kind::Goal;  ///< Goal or Velocity
  glm::dvec2 target{0.0};                                ///< goal point (m) or velocity (m/s)
  std::vector<glm::dvec2> path;  ///< Goal: the routed polyline from where the person was
  std::size_t next = 1;          ///< visitors: index into path of the waypoint pulled to
  double along = 0.0;            ///< placed: metres walked along path
  bool has_joints = false;       ///< joint targets given
  double torso_yaw = 0.0, head_yaw = 0.0, head_pitch = 0.0;  ///< radians, body-relative
};

// A placed person's departure from its route (driven, or walking back after a release).
struct PlacedOffRoute {
  double delay = 0.0;  ///< seconds the route runs late (time away, summed)
  bool off = false;    ///< position/velocity/heading below are where the person is
  glm::dvec2 position{0.0}, velocity{0.0};
  double heading = 0.0;
  double left_at = 0.0;          ///< route time where the person left it, s
  std::vector<glm::dvec2> back;  ///< released: routed path back to the route's point
  double back_along = 0.0;       ///< metres walked along `back`
};

// The simulation state of `frame`; rebuilt from frame 0 when an earlier frame is asked for.
struct World::People {
  int frame = -1;  ///< frame the state below describes; -1 = not started
#ifdef SYNMOV_WORLD_HAVE_CROWD
  std::unique_ptr<crowd::CrowdSimulation> crowd;
#endif
  std::vector<CharacterModel> models;            ///< one per placement (derived from the scene)
  std::vector<Animator> animators;               ///< one per placement (state)
  std::vector<std::uint16_t> ids;                ///< one per placement (derived from the scene)
  std::map<std::uint16_t, DrivenPerson> driven;  ///< by id (state)
  std::vector<PlacedOffRoute> placed;            ///< one per placement (state)
};

}  // namespace synmov
