// CrowdSimulation: the visitor groups of a scene on top of CrowdCore, with leaders from fields/
// (leader_source.cpp) and animation from characters/ (character_bridge.cpp).
#include <algorithm>
#include <cmath>
#include <map>

#include "character_bridge.h"
#include "leader_source.h"
#include "synmov/base/detmath.h"
#include "synmov/base/geometry2d.h"
#include "synmov/crowd.h"

namespace synmov::crowd {

namespace {

// Spawn slots behind the entry door: rows this far apart beyond the wall, columns likewise, m.
constexpr double kSpawnGap = 0.2;
// Extra clearance a spawn slot needs from obstacles beyond the radius, m.
constexpr double kSpawnClearance = 0.05;
// Slots tried per member before giving up.
constexpr int kSpawnRows = 12, kSpawnCols = 9;
// Random jitter of a spawn slot, m (stream SpawnJitter + member of the group).
constexpr double kSpawnJitter = 0.04;
// A member's entry time counts as reached this early, seconds (the rounding of summed steps).
constexpr double kEntryTimeSlack = 1e-9;
// A leaving group heads for a point this far beyond the far wall face plus a radius, m.
constexpr double kExitDepth = 0.5;
// Standing members below this speed look at the exhibit, m/s.
constexpr double kLookSpeed = 0.3;

bool inside_any_room(const Scene& s, glm::dvec2 p) {
  for (const Room& r : s.plan.rooms) {
    bool in = false;
    const auto& q = r.polygon;
    for (std::size_t i = 0, j = q.size() - 1; i < q.size(); j = i++) {
      if ((q[i].y > p.y) != (q[j].y > p.y) &&
          p.x < (q[j].x - q[i].x) * (p.y - q[i].y) / (q[j].y - q[i].y) + q[i].x)
        in = !in;
    }
    if (in) return true;
  }
  return false;
}

}  // namespace

struct CrowdSimulation::Impl {
  Scene scene;
  SimulationOptions opt;
  std::shared_ptr<ObstacleMap> obstacles;
  std::unique_ptr<CrowdCore> core;
  std::unique_ptr<LeaderSource> leaders;
  std::unique_ptr<CharacterBridge> chars;
  struct G {
    bool spawned = false, left = false;
    int core_group = -1;
    std::vector<std::size_t> members;
    LeaderState leader;
  };
  std::vector<G> groups;
  std::vector<int> agent_scene_group;  // by agent index
  // By agent index: the core group of the visitor's own (made when a client first takes it
  // over, kept after), or -1.
  std::vector<int> own_group;
  std::map<std::uint32_t, VisitorDrive> held;  // visitors a client holds, by id
  double time = 0;

  // Where member m of group g first appears: beyond the wall on the far side of its entry door
  // from the room (so it walks in through the doorway), one body and a gap behind the wall
  // face, jittered. Members appear one after another (enter_members).
  glm::dvec2 outside_slot(std::size_t g, int m, const Entrance& e) const {
    RandomStream rs(scene.seed, g, std::uint64_t(StreamPurpose::SpawnJitter) + std::uint64_t(m));
    // x then y, in two statements: argument evaluation order is unspecified (g++ and
    // clang++ differ), so random draws are never two arguments of one call.
    const double jx = rs.uniform(-kSpawnJitter, kSpawnJitter);
    const double jy = rs.uniform(-kSpawnJitter, kSpawnJitter);
    const double depth = 0.5 * scene.plan.wall_thickness + opt.params.radius + kSpawnGap;
    return e.centre - e.inward * depth + glm::dvec2(jx, jy);
  }

  // No active agent closer than two radii and half a gap to p.
  bool spot_free(glm::dvec2 p) const {
    const auto& A = core->agents();
    const double r = opt.params.radius;
    for (std::size_t k = 0; k < A.size(); ++k)
      if (core->active(k) && geo::length(glm::dvec2(A.x[k], A.y[k]) - p) < 2 * r + kSpawnGap * 0.5)
        return false;
    return true;
  }

  void add_member(std::size_t g, glm::dvec2 p, const Entrance& e) {
    G& grp = groups[g];
    const VisitorGroup& vg = scene.groups[g];
    const double pref = std::min(opt.params.max_speed, vg.speed * opt.follower_speed_factor);
    const std::uint32_t id = core->add_agent(p, glm::dvec2(0.0), grp.core_group, pref);
    grp.members.push_back(id - 1);
    agent_scene_group.push_back(int(g));
    own_group.push_back(-1);
    chars->add(id, p, glm::dvec2(0.0), det::atan2(e.inward.y, e.inward.x));
  }

  // The group starts: its leader at the door, its first member outside the door.
  void spawn(std::size_t g) {
    G& grp = groups[g];
    leaders->start(g);
    grp.leader = leaders->state(g);
    grp.core_group = core->add_group(grp.leader.position);
    grp.spawned = true;
    enter_members(g);
    push_drive(g);
  }

  // Members not yet in come in one at a time: member m no earlier than entry_time + m times the
  // time its predecessor needs to walk a body and a gap on, and only when its slot outside the
  // door is free. A door with no room for a body outside (an obstacle there) takes its members
  // at once, inside, in rows behind the door as before.
  void enter_members(std::size_t g) {
    G& grp = groups[g];
    const VisitorGroup& vg = scene.groups[g];
    // All in, or the group is leaving (then the rest never comes in): nothing to do.
    if (int(grp.members.size()) >= vg.size || grp.leader.left) return;
    const Entrance e = leaders->entrance(g);
    const double r = opt.params.radius;
    const double pref = std::min(opt.params.max_speed, vg.speed * opt.follower_speed_factor);
    const double interval = (2 * r + kSpawnGap) / pref;
    while (int(grp.members.size()) < vg.size) {
      const int m = int(grp.members.size());
      const glm::dvec2 p = outside_slot(g, m, e);
      if (obstacles->clearance(p, r + 1.0) < r + kSpawnClearance) {
        spawn_inside(g, e);
        return;
      }
      if (time + kEntryTimeSlack < vg.entry_time + m * interval || !spot_free(p)) return;
      add_member(g, p, e);
    }
  }

  // Every remaining member at once, in rows behind the door inside the room (a door that has no
  // room for a body on its far side).
  void spawn_inside(std::size_t g, const Entrance& e) {
    G& grp = groups[g];
    const VisitorGroup& vg = scene.groups[g];
    const double r = opt.params.radius;
    const double step = 2 * r + kSpawnGap;
    const double depth0 = 0.5 * scene.plan.wall_thickness + r + kSpawnGap;
    for (int m = int(grp.members.size()); m < vg.size; ++m) {
      RandomStream rs(scene.seed, g, std::uint64_t(StreamPurpose::SpawnJitter) + std::uint64_t(m));
      const double jx = rs.uniform(-kSpawnJitter, kSpawnJitter);
      const double jy = rs.uniform(-kSpawnJitter, kSpawnJitter);
      const glm::dvec2 jitter(jx, jy);
      bool placed = false;
      for (int row = 0; row < kSpawnRows && !placed; ++row)
        for (int c = 0; c < kSpawnCols && !placed; ++c) {
          const int col = (c + 1) / 2 * (c % 2 ? 1 : -1);  // 0, 1, -1, 2, -2, ...
          const glm::dvec2 p =
              e.centre + e.inward * (depth0 + row * step) + e.along * (col * step) + jitter;
          if (!inside_any_room(scene, p)) continue;
          if (obstacles->clearance(p, r + 1.0) < r + kSpawnClearance) continue;
          if (!spot_free(p)) continue;
          add_member(g, p, e);
          placed = true;
        }
      if (!placed)
        throw Error("crowd: group '" + vg.id + "': no free spot near door '" + vg.entry_door +
                    "' for member " + std::to_string(m) + " at time " + std::to_string(time) +
                    " s");
    }
  }

  // Where a leaving group heads for: beyond its door's wall on the far side from the room, a
  // body and half a metre behind the wall face (the door the leader leaves by is the entry door).
  glm::dvec2 exit_point(std::size_t g) const {
    const Entrance e = leaders->entrance(g);
    return e.centre - e.inward * (0.5 * scene.plan.wall_thickness + opt.params.radius + kExitDepth);
  }
  // A leaving member is out once wholly beyond the door's wall (its disc behind the far face).
  bool through_exit(std::size_t g, glm::dvec2 p) const {
    const Entrance e = leaders->entrance(g);
    return glm::dot(p - e.centre, e.inward) <=
           -(0.5 * scene.plan.wall_thickness + opt.params.radius);
  }

  void push_drive(std::size_t g) {
    G& grp = groups[g];
    GroupDrive d;
    d.leader = grp.leader.position;
    d.standing = grp.leader.standing;
    // A group whose leader has left walks out through the door: its members follow a point
    // beyond the wall on the far side (exit_point) until they are through (step).
    if (grp.leader.left) {
      d.leader = exit_point(g);
      d.standing = false;
    }
    d.look_at = grp.leader.look_at;
    d.interest_gradient = leaders->interest_gradient(g);
    core->set_drive(grp.core_group, std::move(d));
  }
};

CrowdSimulation::CrowdSimulation(const Scene& scene, const StaticGeometry* geometry,
                                 SimulationOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.scene = scene;
  m.opt = options;
  options.params.validate();
  if (options.threads < 1) throw Error("crowd: SimulationOptions::threads must be >= 1");
  if (!(options.follower_speed_factor > 0) || !std::isfinite(options.follower_speed_factor))
    throw Error("crowd: SimulationOptions::follower_speed_factor must be finite and > 0");
  for (std::size_t g = 0; g < scene.groups.size(); ++g) {
    const VisitorGroup& vg = scene.groups[g];
    const std::string where = "/groups/" + std::to_string(g);
    if (vg.size < 1)
      throw SceneError(scene.source, where + "/size",
                       "a group needs at least one visitor (size " + std::to_string(vg.size) + ")");
    if (!(vg.speed > 0) || !std::isfinite(vg.speed))
      throw SceneError(scene.source, where + "/speed",
                       "leader speed must be finite and > 0 m/s, got " + std::to_string(vg.speed));
    if (!(vg.entry_time >= 0) || !std::isfinite(vg.entry_time))
      throw SceneError(scene.source, where + "/entry_time", "must be finite and >= 0 s");
    if (!(vg.time_budget > 0) || !std::isfinite(vg.time_budget))
      throw SceneError(scene.source, where + "/time_budget", "must be finite and > 0 s");
  }
  m.obstacles = std::make_shared<ObstacleMap>(ObstacleMap::from_scene(scene));
  std::shared_ptr<RayScene> rays =
      geometry
          ? std::make_shared<RayScene>(*geometry)
          : std::make_shared<RayScene>(obstacle_ray_scene(*m.obstacles, scene.plan.wall_height));
  m.core = std::make_unique<CrowdCore>(m.obstacles, rays, options.params, scene.seed);
  m.leaders = std::make_unique<LeaderSource>(m.scene, options.params.radius);
  for (std::size_t g = 0; g < scene.groups.size(); ++g) m.leaders->validate_group(g);
  m.chars = std::make_unique<CharacterBridge>(scene.seed, options.animate);
  m.groups.resize(scene.groups.size());
}

CrowdSimulation::~CrowdSimulation() = default;

double CrowdSimulation::time() const {
  return impl_->time;
}
const CrowdCore& CrowdSimulation::core() const {
  return *impl_->core;
}

void CrowdSimulation::step(double dt) {
  Impl& m = *impl_;
  if (!(dt > 0) || !std::isfinite(dt)) throw Error("crowd: step: dt must be finite and > 0");
  // Groups enter in scene order at their entry time.
  for (std::size_t g = 0; g < m.groups.size(); ++g)
    if (!m.groups[g].spawned && m.scene.groups[g].entry_time <= m.time)
      m.spawn(g);
    else if (m.groups[g].spawned)
      m.enter_members(g);
  for (std::size_t g = 0; g < m.groups.size(); ++g) {
    auto& grp = m.groups[g];
    if (!grp.spawned || grp.left) continue;
    m.leaders->step(g, dt);
    grp.leader = m.leaders->state(g);
    m.push_drive(g);
  }
  // Held visitors' own leaders stand at their client's targets (recorded on their trails).
  for (const auto& [id, d] : m.held) {
    GroupDrive gd;
    gd.leader = d.target;
    m.core->set_drive(m.own_group[id - 1], std::move(gd));
  }
  m.core->step(dt, m.opt.threads);
  m.time += dt;
  const auto& A = m.core->agents();
  for (std::size_t g = 0; g < m.groups.size(); ++g) {
    auto& grp = m.groups[g];
    if (!grp.spawned) continue;
    std::size_t gone = 0;
    for (std::size_t i : grp.members) {
      if (!m.core->active(i)) {
        ++gone;
        continue;
      }
      const glm::dvec2 p(A.x[i], A.y[i]), v(A.vx[i], A.vy[i]);
      const auto held = m.held.find(A.id[i]);
      const VisitorDrive* client = held == m.held.end() ? nullptr : &held->second;
      if (!client && grp.leader.left && m.through_exit(g, p)) {
        m.core->deactivate(i);
        m.chars->remove(A.id[i]);
        ++gone;
        continue;
      }
      std::optional<glm::dvec3> look;
      if (grp.leader.standing && geo::length(v) < kLookSpeed) look = grp.leader.look_at;
      m.chars->update(A.id[i], p, v, A.heading[i], client ? std::nullopt : look, dt, client);
    }
    if (grp.leader.left && gone == grp.members.size()) grp.left = true;
  }
}

void CrowdSimulation::save_state(BinaryWriter& w) const {
  const Impl& m = *impl_;
  w.f64(m.time);
  w.u64(m.groups.size());
  for (const Impl::G& g : m.groups) {
    w.boolean(g.spawned);
    w.boolean(g.left);
    w.i32(g.core_group);
    w.vec(g.members, [](BinaryWriter& w2, std::size_t i) { w2.u64(i); });
  }
  w.vec(m.agent_scene_group, [](BinaryWriter& w2, int g) { w2.i32(g); });
  w.vec(m.own_group, [](BinaryWriter& w2, int g) { w2.i32(g); });
  w.u64(m.held.size());
  for (const auto& [id, d] : m.held) {  // std::map: by id
    w.u32(id);
    w.vec2(d.target);
    w.boolean(d.has_joints);
    w.f64(d.torso_yaw);
    w.f64(d.head_yaw);
    w.f64(d.head_pitch);
  }
  m.core->save_state(w);
  m.leaders->save_state(w);
  m.chars->save_state(w);
}

void CrowdSimulation::load_state(BinaryReader& r) {
  Impl& m = *impl_;
  std::size_t at = r.offset();
  const double time = r.f64("simulation time");
  if (!std::isfinite(time) || time < 0) r.fail("simulation time is not finite and >= 0", at);
  at = r.offset();
  const std::uint64_t ng = r.u64("group count");
  if (ng != m.scene.groups.size())
    r.fail(std::to_string(ng) + " groups for a scene of " + std::to_string(m.scene.groups.size()),
           at);
  std::vector<Impl::G> groups(m.scene.groups.size());
  std::vector<std::size_t> group_at(groups.size());
  for (Impl::G& g : groups) {
    group_at[std::size_t(&g - groups.data())] = r.offset();
    g.spawned = r.boolean("group entered");
    g.left = r.boolean("group left");
    g.core_group = r.i32("group core index");
    g.members = r.vec<std::size_t>(
        "group members", 8, [](BinaryReader& r2) { return std::size_t(r2.u64("group member")); });
  }
  std::vector<int> agent_group =
      r.vec<int>("agent groups", 4, [](BinaryReader& r2) { return r2.i32("agent group"); });
  const std::size_t own_at = r.offset();
  std::vector<int> own =
      r.vec<int>("own groups", 4, [](BinaryReader& r2) { return r2.i32("own group"); });
  std::map<std::uint32_t, VisitorDrive> held;
  const std::size_t nheld = r.count("held visitor count", 4 + 16 + 1 + 24);
  for (std::size_t k = 0; k < nheld; ++k) {
    const std::size_t at_k = r.offset();
    const std::uint32_t id = r.u32("held visitor id");
    VisitorDrive d;
    d.target = r.vec2("held visitor target");
    d.has_joints = r.boolean("held visitor has joints");
    d.torso_yaw = r.f64("held visitor torso yaw");
    d.head_yaw = r.f64("held visitor head yaw");
    d.head_pitch = r.f64("held visitor head pitch");
    if (!std::isfinite(d.target.x) || !std::isfinite(d.target.y) || !std::isfinite(d.torso_yaw) ||
        !std::isfinite(d.head_yaw) || !std::isfinite(d.head_pitch))
      r.fail("held visitor " + std::to_string(id) + " has a non-finite drive", at_k);
    if (!held.emplace(id, d).second)
      r.fail("held visitor " + std::to_string(id) + " is listed twice", at_k);
  }
  m.core->load_state(r);
  at = r.offset();
  m.leaders->load_state(r);
  const std::size_t chars_at = r.offset();
  m.chars->load_state(r, m.core->agents().size());
  // The parts must agree with each other: every index used later is checked here.
  const auto& A = m.core->agents();
  const std::size_t n = A.size();
  if (own.size() != n) r.fail("own groups for " + std::to_string(own.size()) + " agents", own_at);
  for (std::size_t i = 0; i < n; ++i)
    if (own[i] < -1 || own[i] >= m.core->group_count())
      r.fail("agent " + std::to_string(i) + " has an unknown own group", own_at);
  for (const auto& [id, d] : held)
    if (id < 1 || id > n || own[id - 1] < 0 || !m.core->active(id - 1) ||
        A.group[id - 1] != own[id - 1])
      r.fail(
          "held visitor " + std::to_string(id) + " is not a present visitor in a group of its own",
          own_at);
  if (agent_group.size() != n || m.chars->size() != n)
    r.fail("the crowd has " + std::to_string(n) + " agents, its groups list " +
               std::to_string(agent_group.size()) + " and its characters " +
               std::to_string(m.chars->size()),
           chars_at);
  std::vector<int> owner(n, -1);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const Impl::G& grp = groups[g];
    const bool ok_core = grp.spawned ? grp.core_group >= 0 && grp.core_group < m.core->group_count()
                                     : grp.core_group == -1 && grp.members.empty() && !grp.left;
    if (!ok_core || grp.spawned != m.leaders->started(g))
      r.fail("group " + std::to_string(g) + " is inconsistent (entered, core group, leader)",
             group_at[g]);
    for (std::size_t i : grp.members) {
      if (i >= n || owner[i] != -1 || agent_group[i] != int(g) ||
          (A.group[i] != grp.core_group && !(held.count(A.id[i]) && A.group[i] == own[i])))
        r.fail("group " + std::to_string(g) + " lists agent " + std::to_string(i) +
                   " that is not its own",
               group_at[g]);
      owner[i] = int(g);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (owner[i] < 0) r.fail("agent " + std::to_string(i) + " belongs to no group", chars_at);
    if (m.core->active(i) && m.opt.animate && !m.chars->posable(A.id[i]))
      r.fail("present person " + std::to_string(A.id[i]) + " has no animator", chars_at);
  }
  m.time = time;
  m.groups = std::move(groups);
  m.agent_scene_group = std::move(agent_group);
  m.own_group = std::move(own);
  m.held = std::move(held);
  // What the last step gave the core from the leaders, rebuilt from them: the leaders have not
  // moved since (their state is the one LeaderSource::state and interest_gradient read).
  for (std::size_t g = 0; g < m.groups.size(); ++g) {
    Impl::G& grp = m.groups[g];
    if (!grp.spawned) continue;
    grp.leader = m.leaders->state(g);
    if (!grp.left) m.core->set_interest_gradient(grp.core_group, m.leaders->interest_gradient(g));
  }
}

void CrowdSimulation::set_visitor_drive(std::uint32_t id,
                                        const std::optional<VisitorDrive>& drive) {
  Impl& m = *impl_;
  const auto& A = m.core->agents();
  if (id < 1 || id > A.size() || !m.core->active(id - 1))
    throw Error("crowd: set_visitor_drive: no present visitor has id " + std::to_string(id));
  const std::size_t i = id - 1;
  if (!drive) {
    if (m.held.erase(id))
      m.core->set_agent_group(i, m.groups[std::size_t(m.agent_scene_group[i])].core_group);
    return;
  }
  const VisitorDrive& d = *drive;
  if (!std::isfinite(d.target.x) || !std::isfinite(d.target.y) || !std::isfinite(d.torso_yaw) ||
      !std::isfinite(d.head_yaw) || !std::isfinite(d.head_pitch))
    throw Error("crowd: set_visitor_drive: visitor " + std::to_string(id) +
                ": target or joint angles not finite");
  if (m.own_group[i] < 0) m.own_group[i] = m.core->add_group(d.target);
  if (!m.held.count(id)) {
    GroupDrive gd;
    gd.leader = d.target;
    m.core->set_drive(m.own_group[i], std::move(gd));
    m.core->set_agent_group(i, m.own_group[i]);
  }
  m.held[id] = d;
}

double CrowdSimulation::visitor_speed(std::uint32_t id) const {
  const auto& A = impl_->core->agents();
  if (id < 1 || id > A.size()) throw Error("crowd: no visitor has id " + std::to_string(id));
  return A.pref_speed[id - 1];
}

std::vector<AgentView> CrowdSimulation::agents() const {
  const Impl& m = *impl_;
  const auto& A = m.core->agents();
  std::vector<AgentView> out;
  for (std::size_t i = 0; i < A.size(); ++i) {
    if (!m.core->active(i)) continue;
    AgentView v;
    v.id = A.id[i];
    v.group = m.agent_scene_group[i];
    v.position = {A.x[i], A.y[i]};
    v.velocity = {A.vx[i], A.vy[i]};
    v.heading = A.heading[i];
    v.anim_class = m.chars->anim_class(v.id);
    v.anim_name = m.chars->anim_name(v.id);
    v.dominant_exhibit = m.groups[std::size_t(v.group)].leader.dominant;
    out.push_back(std::move(v));
  }
  return out;  // agent index order = id order
}

void CrowdSimulation::posed_meshes(std::vector<Mesh>& dynamic,
                                   std::vector<Material>& dynamic_materials) const {
  std::vector<std::uint32_t> ids;
  for (const AgentView& v : agents()) ids.push_back(v.id);
  impl_->chars->pose(ids, dynamic, dynamic_materials);
}

}  // namespace synmov::crowd
