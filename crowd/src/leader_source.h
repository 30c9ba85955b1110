// Private adapter between crowd/ and fields/: the invisible leaders of the visitor groups (their
// motion along the dominant interest field) and the interest gradient grad E_I used as an extra
// component of the agents' dynamics. The dynamics core never includes fields.h; only this
// adapter does.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "synmov/lib.h"

namespace synmov::crowd {

struct LeaderState {
  glm::dvec2 position{0.0};           ///< x_l(t), m
  bool standing = false;              ///< at its dominant exhibit, enjoying it
  bool left = false;                  ///< reached the exit: the visit is over
  int dominant = -1;                  ///< index into Scene::exhibits, -1 none
  std::optional<glm::dvec3> look_at;  ///< the dominant exhibit's centre, m
};

/// Where a group comes in: the door centre on the wall line, the unit vector along the wall and
/// the unit normal into the entry room, and the usable half width of the opening (m).
struct Entrance {
  glm::dvec2 centre{0.0}, along{1, 0}, inward{0, 1};
  double half_width = 0.5;
};

class LeaderSource {
 public:
  /// Builds the interest fields of the scene once (grid grown by `agent_radius`). Throws
  /// SceneError / Error from fields/ on a bad plan, or Error when crowd/ was built without
  /// fields/.
  LeaderSource(const Scene& scene, double agent_radius);
  ~LeaderSource();

  /// Checks group `g` of the scene (door known, at least one exhibit of interest reachable from
  /// it). Throws Error naming the group.
  void validate_group(std::size_t g) const;
  Entrance entrance(std::size_t g) const;
  /// Creates the leader of group g at its door (call once, at its entry time).
  void start(std::size_t g);
  /// Moves the leader of group g by dt seconds.
  void step(std::size_t g, double dt);
  LeaderState state(std::size_t g) const;
  /// grad E_I of group g's current dominant exhibit (empty when none). The function holds a
  /// snapshot of the interest, so later steps do not change it: pure and thread-safe.
  std::function<glm::dvec2(glm::dvec2)> interest_gradient(std::size_t g) const;
  /// Whether group g's leader has been started.
  bool started(std::size_t g) const;
  /// Checkpoints: per group whether its leader has started, and its state (fields::Leader).
  void save_state(BinaryWriter& out) const;
  /// Starts the saved leaders afresh from the scene and gives them their saved state. Throws
  /// Error (BinaryReader's message) when the bytes do not fit the scene.
  void load_state(BinaryReader& in);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace synmov::crowd
