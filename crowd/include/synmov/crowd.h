// synmov crowd: museum visitors as agents with second-order co-field dynamics (paper Section
// 3), walls and pedestals perceived through Embree rays, groups following invisible leaders
// through a memory of the leader's recent positions, and a swept-disc check that makes wall
// crossing impossible whatever the time step.
//
// Frames and units (see docs/crowd.md):
//  - World x-y plane (z up), metres, seconds; velocities m/s, accelerations m/s^2.
//  - Heading: radians about +z, 0 = facing +x, in (-pi, pi].
//  - Time to impact t_o: seconds, POSITIVE when the agent approaches the obstacle, +inf when it
//    does not (moving away, parallel motion, zero relative velocity). The paper writes the
//    denominator as (xdot - xdot_o).(x - x_o), which is positive when moving apart; synmov uses
//    the closing speed -(xdot - xdot_o).(x - x_o)/|x - x_o| instead (docs/crowd.md).
//
// Determinism: a step reads only the frozen state of the previous step and writes a separate
// buffer; neighbours are ordered by (distance, agent index); random numbers come only from
// RandomStream(seed, group/agent, stream). Trajectories are bit-identical for any thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "synmov/lib.h"
#include "synmov/rays.h"
#include "synmov/scene/obstacle_map.h"

namespace synmov::crowd {

// ---------------------------------------------------------------------------------------------
// Parameters. Every weight, range and radius of the dynamics, with units.

struct CrowdParams {
  // Body and caps
  double radius = 0.25;    ///< body disc radius r, m, > 0
  double max_speed = 2.0;  ///< |xdot| cap, m/s, > 0
  double max_accel = 3.0;  ///< |F| cap, m/s^2, > 0
  // E_C, collision avoidance: F_C = alpha(t_o) n_o, alpha(t) = collision_gain exp(-t^2/(2 tau^2))
  double collision_gain = 4.0;    ///< alpha(0), m/s^2
  double collision_tau = 1.2;     ///< Gaussian width tau, s
  double pass_right_bias = 0.35;  ///< sideways share added to people's n_o (keep right), 1
  double contact_stiffness = 50;  ///< overlap spring k (F = k * depth), 1/s^2
  double neighbour_range = 3.0;   ///< people considered as obstacles within this, m
  int max_neighbours = 10;  ///< the most pressing this many people (overlap, then t_o), [1, 64]
  int wall_rays = 5;        ///< rays in the fan, >= 1 (odd: one straight ahead)
  double wall_ray_spread = 1.0471975511965976;  ///< half angle of the fan, rad (60 deg)
  double wall_ray_length = 3.0;  ///< m; rays are cast only when an obstacle is this close
  double ray_height = 0.3;       ///< height of the collision rays above the floor, m
  double eye_height = 1.6;       ///< height of visibility rays, m
  // E_L, leader following: F_L = delta * sat(x_hat_l - x, d_sat) - gamma xdot (delta / 4 while
  // touching someone between the agent and x_hat_l: people in a jam do not push)
  double leader_stiffness = 1.0;  ///< delta, 1/s^2
  double damping = 2.0;           ///< gamma, 1/s; d_sat = v_pref gamma / delta
  double trail_spacing = 0.25;    ///< leader positions are remembered every this many metres, m
  int trail_capacity = 1024;      ///< remembered positions per group, >= 2
  double trail_reach = 0.5;       ///< a remembered position counts as reached within this, m
  int trail_probes = 3;           ///< extra visibility rays per step searching the memory, >= 0
  double stand_offset = 0.9;  ///< radius of the personal standing spots around a standing leader, m
  // E_F, E_V, flocking and velocity matching over visible group mates
  double flock_gain = 0.25;                  ///< phi: F_F = phi (centre - x), 1/s^2
  double match_gain = 0.5;                   ///< psi: F_V = psi (mean mate velocity - xdot), 1/s
  double flock_range = 4.0;                  ///< mates farther than this are not considered, m
  int max_mates = 6;                         ///< nearest mates tested for visibility, [0, 64]
  double field_of_view = 3.490658503988659;  ///< full angle, rad (200 deg)
  double flock_min_distance = 1.2;           ///< no flocking pull closer than this to the centre, m
  // E_I, interest field (fields/): F_I = interest_gain * grad E_I / |grad E_I|
  double interest_gain = 0.3;  ///< m/s^2
  // Heading
  double turn_rate = 4.0;       ///< rad/s
  double heading_speed = 0.15;  ///< below this the heading turns to the look target, m/s
  // Swept guarantee
  double wall_epsilon = 1e-3;  ///< clipped moves stop this far outside r of an obstacle, m
  /// Accumulate wall-clock time spent inside Embree (statistics only; results unchanged).
  bool profile_embree = false;
  /// Examine every person within range, without the bounds that let the neighbour search stop
  /// early (results unchanged: for tests and benchmarks of those bounds).
  bool exhaustive_neighbour_search = false;

  /// Throws Error naming the field when a value is non-finite or out of its range.
  void validate() const;
};

// ---------------------------------------------------------------------------------------------
// Time to impact and the collision strength

/// Expected time to impact, seconds: gap / closing speed, where closing = -(v_rel . d)/|d|, d =
/// x - x_o (from the obstacle point to the agent), v_rel = xdot - xdot_o, gap = surface gap in
/// metres (negative gaps count as 0). Returns +inf when closing <= 0 (moving apart, parallel,
/// zero relative velocity) or |d| = 0 with no relative velocity; 0 when approaching with gap <=
/// 0. Never NaN for finite input.
double time_to_impact(glm::dvec2 d, glm::dvec2 v_rel, double gap);

/// alpha(t_o) = gain exp(-t_o^2 / (2 tau^2)) for 0 <= t_o <= 8 tau; 0 beyond (exp(-32) of
/// gain) and for t_o = +inf. Positive and decreasing on [0, 8 tau].
double collision_strength(double t_o, double gain, double tau);

// ---------------------------------------------------------------------------------------------
// Obstacles in 2-D (walls and pedestals): the exact geometry behind the swept guarantee. They
// live in lib/scene (synmov/scene/obstacle_map.h) so that world/ routes placed people on them
// also in builds without crowd/; named here too so that crowd code keeps writing them.

using synmov::Obstacle;
using synmov::ObstacleMap;

// ---------------------------------------------------------------------------------------------
// Rays: synmov::RayScene (rays/, Embree 3 finds the triangle; distance and normal are
// recomputed in double). Named here too so that crowd code and its users keep writing RayScene.

using synmov::RayHit;
using synmov::RayScene;

/// The obstacles extruded to vertical prisms from z = 0 to `height` (when no StaticGeometry is
/// available): one outward quad (two triangles) per polygon edge, obstacle by obstacle.
RayScene obstacle_ray_scene(const ObstacleMap& obstacles, double height = 3.0);

// ---------------------------------------------------------------------------------------------
// Leader memory

/// The recent positions of a group's (invisible) leader, one every trail_spacing metres, with
/// increasing sequence numbers. Followers steer to the newest remembered position they see.
class LeaderTrail {
 public:
  explicit LeaderTrail(int capacity = 1024, double spacing = 0.25);
  /// Records the leader at p (always when empty, else when p is `spacing` from the newest).
  void record(glm::dvec2 p);
  /// Forces a record (the leader's current standing spot).
  void record_always(glm::dvec2 p);
  bool empty() const { return count_ == 0; }
  std::uint64_t newest_seq() const { return next_seq_ - 1; }
  std::uint64_t oldest_seq() const { return next_seq_ - count_; }
  /// Position with sequence number seq, clamped into [oldest, newest].
  glm::dvec2 at(std::uint64_t seq) const;
  /// Checkpoints: the remembered positions and sequence numbers, bit for bit.
  void save_state(BinaryWriter& out) const;
  /// Continues from save_state of a trail of the same capacity. Throws Error when it does not
  /// fit (other capacity, more remembered than recorded).
  void load_state(BinaryReader& in);

 private:
  std::vector<glm::dvec2> ring_;
  std::uint64_t next_seq_ = 0, count_ = 0;
  double spacing_;
};

// ---------------------------------------------------------------------------------------------
// The dynamics core (no dependency on fields/ or characters/)

/// Per-agent state, structure of arrays, indexed by agent index (spawn order).
struct AgentArrays {
  std::vector<double> x, y, vx, vy, heading;
  std::vector<double> ax, ay;      ///< field acceleration of the last step (capped), m/s^2
  std::vector<double> pref_speed;  ///< v_pref, m/s
  std::vector<double> ox, oy;      ///< personal standing offset, m
  std::vector<int> group;
  std::vector<std::uint32_t> id;         ///< stable person id >= 1
  std::vector<std::uint64_t> trail_seq;  ///< remembered leader position followed
  /// Bit 0: the last move was clipped by the swept wall check; bit 1: a contact impulse with an
  /// overlapping person. Steps with contact are inelastic collisions (outside the caps).
  std::vector<std::uint8_t> contact;
  std::vector<std::uint32_t> rays;  ///< rays cast in the last step (all substeps)
  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
};

/// What drives a group: its leader (position per step), optionally an interest gradient.
struct GroupDrive {
  glm::dvec2 leader{0.0};             ///< x_l(t), m
  bool standing = false;              ///< leader stands enjoying an exhibit: followers take spots
  std::optional<glm::dvec3> look_at;  ///< what standing members look at, world m
  /// grad E_I of the dominant exhibit at a point (pure, thread-safe), or empty.
  std::function<glm::dvec2(glm::dvec2)> interest_gradient;
};

struct StepStats {
  std::uint64_t agent_steps = 0, rays = 0, contacts = 0;
  /// People examined by the neighbour search (distance computed), summed over agents and
  /// substeps: the cost driver of dense crowds.
  std::uint64_t candidates = 0;
  double embree_seconds = 0;  ///< only with profile_embree
};

class CrowdCore {
 public:
  /// `rays` may be null (then an extruded copy of the obstacles is built). Both must outlive
  /// the core when given.
  CrowdCore(std::shared_ptr<const ObstacleMap> obstacles, std::shared_ptr<const RayScene> rays,
            CrowdParams params, std::uint64_t seed = 1);
  ~CrowdCore();

  /// A new group led from `leader`. Returns its index.
  int add_group(glm::dvec2 leader);
  /// Sets the group's drive for the next step and records the leader in its trail.
  void set_drive(int group, GroupDrive drive);
  /// Adds an agent. Throws Error when the position is not finite, inside or within `radius` of
  /// an obstacle, the group is unknown, or pref_speed is not in (0, max_speed].
  std::uint32_t add_agent(glm::dvec2 position, glm::dvec2 velocity, int group, double pref_speed);
  /// Removes an agent from the dynamics (it left the museum); its slot stays.
  void deactivate(std::size_t agent);
  bool active(std::size_t agent) const { return active_[agent] != 0; }

  /// One step of dt seconds (finite, > 0) on `threads` workers (>= 1). Internally split into
  /// ceil(dt / h_max) equal substeps, h_max = 0.5 radius / max_speed (nobody moves more than a
  /// quarter diameter per substep), each a two-phase update; drives are held over the step.
  void step(double dt, int threads = 1);

  const AgentArrays& agents() const { return a_; }
  const CrowdParams& params() const { return params_; }
  const LeaderTrail& trail(int group) const;
  const GroupDrive& drive(int group) const;
  int group_count() const { return int(groups_.size()); }
  const ObstacleMap& obstacles() const { return *obstacles_; }
  const RayScene& rays() const { return *rays_; }
  StepStats last_stats() const { return last_; }
  StepStats total_stats() const { return total_; }
  double time() const { return time_; }
  /// SHA-256 of the bytes of x, y, vx, vy, heading (for thread-independence checks).
  std::string state_hash() const;

  /// Checkpoints (docs/checkpoints.md): every agent array, which agents are active, each
  /// group's trail and drive, the time and the step statistics, bit for bit. Not stored: a
  /// drive's interest_gradient (a function; the owner sets it again with
  /// set_interest_gradient), the obstacles, rays and parameters (given to the constructor) and
  /// the neighbour grid (rebuilt every substep).
  void save_state(BinaryWriter& out) const;
  /// Replaces this core's state by a save_state of a core with the same obstacles, rays,
  /// parameters and seed: later steps are bit for bit those of the saved core, on any number of
  /// threads. Throws Error (BinaryReader's message) when the bytes are truncated or do not fit
  /// (a group index out of range, a trail of another capacity, non-finite state); the core is
  /// then unchanged.
  void load_state(BinaryReader& in);
  /// Moves agent `agent` (index) into group `group`: from the next step it follows that group's
  /// trail from its newest position (issue 17: a visitor taken over by a client gets a group
  /// of its own). Throws Error for an unknown agent or group.
  void set_agent_group(std::size_t agent, int group);
  /// Sets a group's interest gradient alone (no trail record, unlike set_drive).
  void set_interest_gradient(int group, std::function<glm::dvec2(glm::dvec2)> gradient);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::shared_ptr<const ObstacleMap> obstacles_;
  std::shared_ptr<const RayScene> rays_;
  CrowdParams params_;
  std::uint64_t seed_;
  AgentArrays a_, next_;
  std::vector<std::uint8_t> active_;
  struct Group {
    LeaderTrail trail;
    GroupDrive drive;
  };
  std::vector<Group> groups_;
  StepStats last_, total_;
  double time_ = 0;
  void substep(double dt, int threads, bool first);
  friend struct StepKernel;
};

// ---------------------------------------------------------------------------------------------
// The whole system: visitor groups of a scene

struct SimulationOptions {
  CrowdParams params{};
  int threads = 1;  ///< workers, >= 1; results do not depend on it
  /// Run a characters/ animator per person (needed for posed_meshes); otherwise only the
  /// animation class is tracked.
  bool animate = true;
  /// Followers' preferred speed = this times the group's leader speed (capped at max_speed),
  /// so they keep up with the leader, 1.
  double follower_speed_factor = 1.2;
};

/// One person as seen from outside.
struct AgentView {
  std::uint32_t id = 0;       ///< stable person id >= 1 (the instance id in renders)
  int group = 0;              ///< index into Scene::groups
  glm::dvec2 position{0.0};   ///< m
  glm::dvec2 velocity{0.0};   ///< m/s
  double heading = 0;         ///< rad
  int anim_class = 0;         ///< characters' AnimClass as an integer (0 Idle, 1 Walk, ...)
  std::string anim_name;      ///< "idle", "walk", ...
  int dominant_exhibit = -1;  ///< index into Scene::exhibits, -1 none
};

/// A character client's hold on one visitor for the next steps (issue 17; world/ keeps the
/// commands, routes goals and sets this before every step). The visitor leaves its group's
/// trail for a group of its own whose leader stands at `target`: the same pull, collision
/// avoidance, visibility rays and swept wall guarantee as every visitor.
struct VisitorDrive {
  /// Where the visitor is pulled, world metres: the next waypoint of a routed goal, or the
  /// visitor's position plus a wished velocity times damping / leader_stiffness (the pull's
  /// steady state is then that velocity, capped at the preferred speed).
  glm::dvec2 target{0.0};
  /// Joint targets relative to the body heading, radians (characters'
  /// joints_from_body_angles), or none: the joints do what they would (look at exhibits).
  bool has_joints = false;
  double torso_yaw = 0.0, head_yaw = 0.0, head_pitch = 0.0;
};

/// Visitor groups of a scene: they enter through their door from outside from their entry time
/// on, one member after another (each appears beyond the wall on the far side of the door and
/// walks in; jitter from RandomStream(seed, group, member)), follow their leader (driven by the
/// dominant interest field, fields/), stand and look at what they enjoy, and leave through the
/// same door when the time budget is spent (docs/crowd.md section 4).
class CrowdSimulation {
 public:
  /// Throws SceneError / Error on bad groups (unknown door, speed <= 0, no reachable exhibit
  /// of interest...). `geometry` may be null: rays then use extruded floor-plan obstacles.
  CrowdSimulation(const Scene& scene, const StaticGeometry* geometry,
                  SimulationOptions options = {});
  ~CrowdSimulation();
  CrowdSimulation(const CrowdSimulation&) = delete;
  CrowdSimulation& operator=(const CrowdSimulation&) = delete;

  /// Advances by dt seconds (> 0).
  void step(double dt);
  double time() const;
  /// People present now, sorted by id.
  std::vector<AgentView> agents() const;
  /// Takes visitor `id` (present) over for the following steps, or with nullopt gives it back
  /// to its group (it then follows its group's trail from the newest position it can see).
  /// Throws Error when no present visitor has that id or the target is not finite. Which
  /// visitors are held and their own groups are part of save_state; the drives themselves are
  /// the caller's to set again after load_state (world/ does, before every step).
  void set_visitor_drive(std::uint32_t id, const std::optional<VisitorDrive>& drive);
  /// The preferred speed of visitor `id`, m/s (what a routed goal is walked at).
  double visitor_speed(std::uint32_t id) const;
  /// Posed world meshes of every present person (instance_id = person id), for rendering.
  void posed_meshes(std::vector<Mesh>& dynamic, std::vector<Material>& dynamic_materials) const;
  const CrowdCore& core() const;

  /// Checkpoints (docs/checkpoints.md): the core's state, which groups have entered and left,
  /// their members and leaders (interest left, tour progress), the time and every person's
  /// animation state, bit for bit. The obstacles, rays, interest fields and character models
  /// are rebuilt from the scene, not stored.
  void save_state(BinaryWriter& out) const;
  /// Replaces the state of this simulation (made from the same scene and options, any thread
  /// count) by a save_state: later steps are bit for bit those of the saved simulation. Throws
  /// Error (BinaryReader's message) when the bytes are truncated or do not fit the scene; the
  /// simulation is then in an unspecified (valid, destructible) state: discard it, as
  /// World::restore_checkpoint does.
  void load_state(BinaryReader& in);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Top-down picture of paths over the floor plan: walls and pedestals dark, each path a line
/// in its person's id colour. `paths[k]` is a polyline, `ids[k]` its person id.
Image<std::uint8_t> draw_paths(const Scene& scene, const ObstacleMap& obstacles,
                               const std::vector<std::vector<glm::dvec2>>& paths,
                               const std::vector<std::uint32_t>& ids, double pixels_per_metre);

}  // namespace synmov::crowd
