// The co-field dynamics (paper Section 3): F = -grad E with E = E_C + E_L + E_F + E_V (+ E_I),
// integrated as x += v dt + F dt^2 / 2, v += F dt, with caps on |F| and |v|, and the swept
// check behind every move. A step has two phases: every agent reads the frozen state of the
// last step and writes its next state into a separate buffer; then all commit.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "synmov/base/detmath.h"
#include "synmov/base/geometry2d.h"
#include "synmov/base/parallel.h"
#include "synmov/crowd.h"

namespace synmov::crowd {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = std::numbers::pi;
// alpha(t_o) is 0 beyond this many tau (exp(-32) = 1.3e-14 of alpha(0)), 1.
constexpr double kAlphaCutoff = 8.0;
// The people part of E_C is capped at this many collision_gain, 1.
constexpr double kAvoidCapFactor = 1.0;
// Below this speed the collision-ray fan points along the heading instead of the velocity, m/s.
constexpr double kFanSpeed = 0.05;
// Ray hits whose normal is this close to vertical (floors, ceilings) are not walls, 1.
constexpr double kMinWallNormalXY = 0.5;
// Blocked agents (touching, within kBlockGap, someone between them and their target) pull
// towards the target with this share of the leader stiffness: people in a jam do not push, m
// and 1.
constexpr double kBlockGap = 0.02;
constexpr double kBlockedPull = 0.25;
// Blocked head-on (the one in the way walks towards this agent): a push to the right of the
// target direction with this share of the leader pull, so two people stuck face to face step
// aside instead of waiting for each other (lanes form in counterflow), 1.
constexpr double kSidestepPull = 0.5;
// Side rays see obstacles up to this far beside the body's line of motion, m.
constexpr double kWallLateralMargin = 0.1;
// Two ray hits on planes whose normals agree this well and whose gaps agree within
// kSamePlaneGap are the same wall (counted once), 1 and metres.
constexpr double kSamePlaneCos = 0.99;
constexpr double kSamePlaneGap = 0.01;
// Stability of the explicit step for any dt: spring and damping gains are limited so that
// gamma dt <= 1, delta dt^2 <= 1/2, contact k dt^2 <= 1 (contacts are one-sided and their
// closing velocity is removed each step, so the spring cannot ring; this only keeps one step's
// push below the depth).
constexpr double kMaxDampingDt = 1.0;
constexpr double kMaxSpringDt2 = 0.5;
constexpr double kMaxContactDt2 = 1.0;
// Overlap relaxation: each agent of an overlapping pair moves away by this share of the depth
// (both do, so one pair alone separates fully in a step), 1; total per step at most this share
// of r (a Jacobi pass over frozen positions: crowded agents are not thrown far).
constexpr double kRelaxShare = 0.5;
constexpr double kRelaxMaxOfRadius = 0.5;
// Substeps: at most this many radii travelled per substep (0.5: a quarter diameter), so the
// discrete contact handling holds for any dt; at most kMaxSubsteps substeps per step.
constexpr double kSubstepTravel = 0.5;
constexpr int kMaxSubsteps = 4096;
// Neighbour grid: cells of range / kCellsPerRange (rings let the search stop early), at most
// kCellsPerAgent cells per active agent plus kMinCells (cells grow on sparse, wide crowds).
constexpr double kCellsPerRange = 3.0;
// Runs of cells in one ring of the neighbour search: 4 per ring index (2 rows, 2 columns of
// 2k - 1 cells); rings <= ceil(kCellsPerRange) + 1 (rounding of range / cell).
constexpr int kMaxRunsPerRing = 4 * (int(kCellsPerRange) + 2);
// Rays a stuck agent may cast looking back along its leader's trail for a visible position
// (1, 2, 4, ... 2^(k-1) positions back: 64 m of trail at the default spacing).
constexpr int kBackProbes = 8;
// Neighbour slots filtered per block of the branch-free first pass.
constexpr std::uint32_t kScanBlock = 128;
// The people-key lower bound of a ring is shrunk by this relative margin before it may end the
// search (rounding of the bound against the computed keys), 1.
constexpr double kKeyBoundMargin = 1e-9;
constexpr double kCellsPerAgent = 4.0;
// Kinematic people (not moved by the crowd): the largest radius accepted, m.
constexpr double kMaxKinematicRadius = 100.0;
constexpr double kMinCells = 4096.0;

// The k smallest (key, tie, index) triples offered, in that order; k <= kMaxSelected.
constexpr int kMaxSelected = 64;
struct Nearest {
  double key[kMaxSelected];
  std::uint64_t tie[kMaxSelected];
  std::uint32_t j[kMaxSelected];
  double aux[kMaxSelected];  // payload carried with the entry (people: centre distance, m)
  int n = 0, cap = 0;
  void reset(int k) { n = 0, cap = k; }
  // Ties of equal keys compare mix64(tie) when hash_ties (people: the tie is the pair's ids,
  // hashed only when needed, which is rare), else the tie itself.
  bool hash_ties = false;
  bool less(double k1, std::uint64_t t1, std::uint32_t j1, double k2, std::uint64_t t2,
            std::uint32_t j2) const {
    if (k1 != k2) return k1 < k2;
    if (t1 != t2) return hash_ties ? mix64(t1) < mix64(t2) : t1 < t2;
    return j1 < j2;
  }
  bool full() const { return n == cap; }
  double worst() const { return key[n - 1]; }
  /// Whether a key could enter (cheap test before computing the tie-break).
  bool wants(double kk) const { return cap > 0 && (n < cap || !(kk > key[n - 1])); }
  void offer(double kk, std::uint64_t tt, std::uint32_t jj, double xx = 0) {
    if (cap == 0) return;
    if (n == cap) {
      if (!less(kk, tt, jj, key[n - 1], tie[n - 1], j[n - 1])) return;
      --n;
    }
    int q = n++;
    while (q > 0 && less(kk, tt, jj, key[q - 1], tie[q - 1], j[q - 1])) {
      key[q] = key[q - 1], tie[q] = tie[q - 1], j[q] = j[q - 1], aux[q] = aux[q - 1];
      --q;
    }
    key[q] = kk, tie[q] = tt, j[q] = jj, aux[q] = xx;
  }
};

// floor(x) as an integer for |x| < 2^62, without a libm call (floor is one on baseline x86-64).
std::int64_t floor_to_int(double x) {
  const std::int64_t t = std::int64_t(x);  // towards zero
  return double(t) > x ? t - 1 : t;
}

double wrap_angle(double a) {
  // (-pi, pi]. fmod is the identity below 2 pi (exact), so it is skipped there.
  if (!(std::abs(a) < 2 * kPi)) a = std::fmod(a, 2 * kPi);
  if (a <= -kPi) a += 2 * kPi;
  if (a > kPi) a -= 2 * kPi;
  return a;
}

void check_range(const char* name, double v, double lo, double hi, bool lo_open) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
  if (!ok)
    throw Error(std::string("crowd: CrowdParams::") + name + " = " + std::to_string(v) +
                " is out of its range " + (lo_open ? "(" : "[") + std::to_string(lo) + ", " +
                std::to_string(hi) + "]");
}

}  // namespace

void CrowdParams::validate() const {
  const double big = 1e6;
  check_range("radius", radius, 0, 100, true);
  check_range("max_speed", max_speed, 0, big, true);
  check_range("max_accel", max_accel, 0, big, true);
  check_range("collision_gain", collision_gain, 0, big, false);
  check_range("collision_tau", collision_tau, 0, big, true);
  check_range("pass_right_bias", pass_right_bias, 0, 10, false);
  check_range("contact_stiffness", contact_stiffness, 0, big, false);
  check_range("neighbour_range", neighbour_range, 0, big, true);
  check_range("max_neighbours", max_neighbours, 1, kMaxSelected, false);
  check_range("wall_rays", wall_rays, 1, 64, false);
  check_range("wall_ray_spread", wall_ray_spread, 0, kPi, false);
  check_range("wall_ray_length", wall_ray_length, 0, big, true);
  check_range("ray_height", ray_height, 0, big, false);
  check_range("eye_height", eye_height, 0, big, false);
  check_range("leader_stiffness", leader_stiffness, 0, big, true);
  check_range("damping", damping, 0, big, true);
  check_range("trail_spacing", trail_spacing, 0, big, true);
  check_range("trail_capacity", trail_capacity, 2, 1 << 24, false);
  check_range("trail_reach", trail_reach, 0, big, false);
  check_range("trail_probes", trail_probes, 0, 64, false);
  check_range("stand_offset", stand_offset, 0, big, false);
  check_range("flock_gain", flock_gain, 0, big, false);
  check_range("match_gain", match_gain, 0, big, false);
  check_range("flock_range", flock_range, 0, big, false);
  check_range("max_mates", max_mates, 0, kMaxSelected, false);
  check_range("field_of_view", field_of_view, 0, 2 * kPi, false);
  check_range("flock_min_distance", flock_min_distance, 0, big, false);
  check_range("interest_gain", interest_gain, 0, big, false);
  check_range("turn_rate", turn_rate, 0, big, true);
  check_range("heading_speed", heading_speed, 0, big, false);
  check_range("wall_epsilon", wall_epsilon, 0, 1, true);
}

namespace {

// time_to_impact with |d| known (the kernel has it from the neighbour search).
inline double impact_time(glm::dvec2 d, double dist, glm::dvec2 v_rel, double gap) {
  if (!(dist > 0)) {
    // Same point: any relative velocity is an approach from some side; none is no approach.
    return v_rel.x != 0 || v_rel.y != 0 ? 0.0 : kInf;
  }
  const double closing = -geo::dot(v_rel, d) / dist;  // m/s, > 0 approaching
  if (!(closing > 0)) return kInf;
  return std::max(gap, 0.0) / closing;
}

inline double strength(double t_o, double gain, double tau) {
  if (!(t_o < kInf)) return 0.0;
  const double s = t_o / tau;
  if (s > kAlphaCutoff) return 0.0;
  return gain * det::exp(-0.5 * s * s);
}

}  // namespace

double time_to_impact(glm::dvec2 d, glm::dvec2 v_rel, double gap) {
  return impact_time(d, geo::length(d), v_rel, gap);
}

double collision_strength(double t_o, double gain, double tau) {
  return strength(t_o, gain, tau);
}

LeaderTrail::LeaderTrail(int capacity, double spacing)
    : ring_(std::size_t(std::max(capacity, 2))), spacing_(spacing) {}

void LeaderTrail::record_always(glm::dvec2 p) {
  ring_[next_seq_ % ring_.size()] = p;
  ++next_seq_;
  count_ = std::min<std::uint64_t>(count_ + 1, ring_.size());
}

void LeaderTrail::record(glm::dvec2 p) {
  if (count_ == 0 || geo::length(p - at(newest_seq())) >= spacing_) record_always(p);
}

glm::dvec2 LeaderTrail::at(std::uint64_t seq) const {
  SYNMOV_INVARIANT(count_ > 0, "trail_not_empty");
  seq = std::clamp(seq, oldest_seq(), newest_seq());
  return ring_[seq % ring_.size()];
}

void LeaderTrail::save_state(BinaryWriter& w) const {
  w.vec(ring_, [](BinaryWriter& w2, glm::dvec2 p) { w2.vec2(p); });
  w.u64(next_seq_);
  w.u64(count_);
}

void LeaderTrail::load_state(BinaryReader& r) {
  std::size_t at = r.offset();
  std::vector<glm::dvec2> ring =
      r.vec<glm::dvec2>("trail positions", 16, [](BinaryReader& r2) { return r2.vec2("trail"); });
  if (ring.size() != ring_.size())
    r.fail("a trail of " + std::to_string(ring.size()) + " positions for a capacity of " +
               std::to_string(ring_.size()),
           at);
  at = r.offset();
  const std::uint64_t next = r.u64("trail next sequence number");
  const std::uint64_t count = r.u64("trail count");
  if (count > ring.size() || count > next || (count == 0 && next != 0))
    r.fail("trail count " + std::to_string(count) + " does not fit " + std::to_string(next) +
               " records in " + std::to_string(ring.size()) + " slots",
           at);
  ring_ = std::move(ring);
  next_seq_ = next;
  count_ = count;
}

void AgentArrays::resize(std::size_t n) {
  for (auto* v : {&x, &y, &vx, &vy, &heading, &ax, &ay, &pref_speed, &ox, &oy}) v->resize(n);
  group.resize(n);
  id.resize(n);
  trail_seq.resize(n);
  contact.resize(n);
  rays.resize(n);
}

// ---------------------------------------------------------------------------------------------

struct CrowdCore::Impl {
  ThreadPool pool;
  // Dense grid of the frozen state: the agents of cell c are slots [cell_start[c],
  // cell_start[c + 1]) of the cell-ordered copies below, in increasing agent index (counting
  // sort). The copies (position, velocity, group, index) make a row of cells one contiguous
  // run of memory for the neighbour scan.
  std::vector<std::uint32_t> cell_start, cell_items, cell_of;
  std::vector<double> cx, cy, cvx, cvy;
  std::vector<std::int32_t> cgroup;
  double cell = 1, gx0 = 0, gy0 = 0;
  double max_frozen_speed = 0;  // fastest active agent of the frozen state, m/s
  std::int64_t ncx = 1, ncy = 1;
  int rings = 1;  // rings of cells that cover the query range
  std::vector<std::uint32_t> fill;
  struct Scratch {
    Nearest people, mates;
    double embree_seconds = 0;
    std::uint64_t candidates = 0;
  };
  std::vector<Scratch> scratch;
  std::vector<double> step_x0, step_y0;  // positions at the start of a multi-substep step
  // Kinematic people's centres during the current substep (position + velocity t), m.
  std::vector<glm::dvec2> kin_p;
};

CrowdCore::CrowdCore(std::shared_ptr<const ObstacleMap> obstacles,
                     std::shared_ptr<const RayScene> rays, CrowdParams params, std::uint64_t seed)
    : impl_(std::make_unique<Impl>()),
      obstacles_(std::move(obstacles)),
      rays_(std::move(rays)),
      params_(params),
      seed_(seed) {
  params_.validate();
  if (!obstacles_) obstacles_ = std::make_shared<ObstacleMap>();
  if (!rays_) rays_ = std::make_shared<RayScene>(obstacle_ray_scene(*obstacles_));
}

CrowdCore::~CrowdCore() = default;

int CrowdCore::add_group(glm::dvec2 leader) {
  if (!std::isfinite(leader.x) || !std::isfinite(leader.y))
    throw Error("crowd: group leader position is not finite");
  Group g{LeaderTrail(params_.trail_capacity, params_.trail_spacing), GroupDrive{}};
  g.drive.leader = leader;
  g.trail.record_always(leader);
  groups_.push_back(std::move(g));
  return int(groups_.size()) - 1;
}

void CrowdCore::set_drive(int group, GroupDrive drive) {
  if (group < 0 || group >= int(groups_.size()))
    throw Error("crowd: set_drive: unknown group " + std::to_string(group));
  if (!std::isfinite(drive.leader.x) || !std::isfinite(drive.leader.y))
    throw Error("crowd: group " + std::to_string(group) + ": leader position is not finite");
  Group& g = groups_[std::size_t(group)];
  g.trail.record(drive.leader);
  // A standing leader's exact spot is remembered, so followers gather around it.
  if (drive.standing && g.trail.at(g.trail.newest_seq()) != drive.leader)
    g.trail.record_always(drive.leader);
  g.drive = std::move(drive);
}

const LeaderTrail& CrowdCore::trail(int group) const {
  return groups_.at(std::size_t(group)).trail;
}
const GroupDrive& CrowdCore::drive(int group) const {
  return groups_.at(std::size_t(group)).drive;
}

std::uint32_t CrowdCore::add_agent(glm::dvec2 p, glm::dvec2 v, int group, double pref_speed) {
  const std::uint32_t id = std::uint32_t(a_.size() + 1);
  const std::string who = "crowd: agent " + std::to_string(id);
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(v.x) || !std::isfinite(v.y))
    throw Error(who + ": position or velocity is not finite");
  if (group < 0 || group >= int(groups_.size()))
    throw Error(who + ": unknown group " + std::to_string(group));
  if (!(pref_speed > 0) || !(pref_speed <= params_.max_speed))
    throw Error(who + ": preferred speed " + std::to_string(pref_speed) +
                " m/s is not in (0, max_speed = " + std::to_string(params_.max_speed) + "]");
  int which = -1;
  const double c = obstacles_->clearance(p, params_.radius * 2, &which);
  if (c < params_.radius) {
    throw Error(who + " spawned at (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ") " +
                (c == 0 ? "inside" : "within its radius of") + " obstacle '" +
                obstacles_->obstacles()[std::size_t(which)].name + "'");
  }
  const std::size_t i = a_.size();
  a_.resize(i + 1);
  a_.x[i] = p.x;
  a_.y[i] = p.y;
  a_.vx[i] = v.x;
  a_.vy[i] = v.y;
  const double sp = geo::length(v);
  a_.heading[i] = sp > 0 ? det::atan2(v.y, v.x) : 0.0;
  a_.ax[i] = a_.ay[i] = 0;
  a_.pref_speed[i] = pref_speed;
  // Personal standing spot around a standing leader.
  RandomStream rs(seed_, id, StreamPurpose::StandingSpot);
  const double ang = rs.uniform(0, 2 * kPi), rad = params_.stand_offset * std::sqrt(rs.uniform());
  a_.ox[i] = rad * det::cos(ang);
  a_.oy[i] = rad * det::sin(ang);
  a_.group[i] = group;
  a_.id[i] = id;
  a_.trail_seq[i] = groups_[std::size_t(group)].trail.newest_seq();
  a_.contact[i] = 0;
  a_.rays[i] = 0;
  active_.push_back(1);
  return id;
}

void CrowdCore::set_agent_group(std::size_t agent, int group) {
  if (agent >= a_.size())
    throw Error("crowd: set_agent_group: unknown agent " + std::to_string(agent));
  if (group < 0 || group >= int(groups_.size()))
    throw Error("crowd: set_agent_group: unknown group " + std::to_string(group));
  a_.group[agent] = group;
  a_.trail_seq[agent] = groups_[std::size_t(group)].trail.newest_seq();
}

void CrowdCore::deactivate(std::size_t agent) {
  active_.at(agent) = 0;
}

void CrowdCore::set_kinematic_people(std::span<const KinematicPerson> people) {
  for (std::size_t k = 0; k < people.size(); ++k) {
    const KinematicPerson& q = people[k];
    const std::string who = "crowd: set_kinematic_people: entry " + std::to_string(k) + " (id " +
                            std::to_string(q.id) + ")";
    if (!std::isfinite(q.position.x) || !std::isfinite(q.position.y) ||
        !std::isfinite(q.velocity.x) || !std::isfinite(q.velocity.y))
      throw Error(who + ": position or velocity is not finite");
    if (!(q.radius > 0) || !(q.radius <= kMaxKinematicRadius))
      throw Error(who + ": radius " + std::to_string(q.radius) + " m is not in (0, " +
                  std::to_string(kMaxKinematicRadius) + "]");
  }
  kinematic_.assign(people.begin(), people.end());
}

namespace {

// Whether the segment a-b passes closer than `radius` to c (2-D), neither end inside the disc.
bool segment_hits_disc(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, double radius) {
  const double r2 = radius * radius;
  const glm::dvec2 ca = a - c, cb = b - c;
  if (geo::dot(ca, ca) <= r2 || geo::dot(cb, cb) <= r2) return false;
  const glm::dvec2 ab = b - a;
  const double l2 = geo::dot(ab, ab);
  if (!(l2 > 0)) return false;
  const double t = std::clamp(-geo::dot(ca, ab) / l2, 0.0, 1.0);
  const glm::dvec2 q = ca + ab * t;
  return geo::dot(q, q) < r2;
}

}  // namespace

bool CrowdCore::sight_clear(glm::dvec2 from, glm::dvec2 to) const {
  for (const KinematicPerson& k : kinematic_)
    if (segment_hits_disc(from, to, k.position, k.radius)) return false;
  return !rays_->occluded(glm::dvec3(from, params_.eye_height), glm::dvec3(to, params_.eye_height));
}

namespace {

void write_stats(BinaryWriter& w, const StepStats& s) {
  w.u64(s.agent_steps);
  w.u64(s.rays);
  w.u64(s.contacts);
  w.u64(s.candidates);
  w.f64(s.embree_seconds);
}

StepStats read_stats(BinaryReader& r) {
  StepStats s;
  s.agent_steps = r.u64("step statistics");
  s.rays = r.u64("step statistics");
  s.contacts = r.u64("step statistics");
  s.candidates = r.u64("step statistics");
  s.embree_seconds = r.f64("step statistics");
  return s;
}

}  // namespace

void CrowdCore::save_state(BinaryWriter& w) const {
  const std::size_t n = a_.size();
  w.u64(n);
  for (const auto* v :
       {&a_.x, &a_.y, &a_.vx, &a_.vy, &a_.heading, &a_.ax, &a_.ay, &a_.pref_speed, &a_.ox, &a_.oy})
    for (double d : *v) w.f64(d);
  for (std::size_t i = 0; i < n; ++i) {
    w.i32(a_.group[i]);
    w.u32(a_.id[i]);
    w.u64(a_.trail_seq[i]);
    w.u8(a_.contact[i]);
    w.u32(a_.rays[i]);
    w.u8(active_[i]);
  }
  w.u64(groups_.size());
  for (const Group& g : groups_) {
    g.trail.save_state(w);
    w.vec2(g.drive.leader);
    w.boolean(g.drive.standing);
    w.boolean(g.drive.look_at.has_value());
    if (g.drive.look_at) w.vec3(*g.drive.look_at);
  }
  write_stats(w, last_);
  write_stats(w, total_);
  w.f64(time_);
}

void CrowdCore::load_state(BinaryReader& r) {
  // Per agent: 10 doubles, then group, id, trail_seq, contact, rays and active.
  constexpr std::size_t kAgentBytes = 10 * 8 + 4 + 4 + 8 + 1 + 4 + 1;
  const std::size_t n = r.count("agent count", kAgentBytes);
  AgentArrays a;
  a.resize(n);
  std::vector<std::uint8_t> active(n);
  for (auto* v : {&a.x, &a.y, &a.vx, &a.vy, &a.heading, &a.ax, &a.ay, &a.pref_speed, &a.ox, &a.oy})
    for (double& d : *v) {
      const std::size_t at = r.offset();
      d = r.f64("agent state");
      if (!std::isfinite(d)) r.fail("agent state is not finite", at);
    }
  std::vector<std::size_t> group_at(n);
  for (std::size_t i = 0; i < n; ++i) {
    group_at[i] = r.offset();
    a.group[i] = r.i32("agent group");
    const std::size_t at = r.offset();
    a.id[i] = r.u32("agent id");
    if (a.id[i] != i + 1)
      r.fail("agent " + std::to_string(i) + " has id " + std::to_string(a.id[i]) + ", not " +
                 std::to_string(i + 1),
             at);
    a.trail_seq[i] = r.u64("agent trail position");
    a.contact[i] = r.u8("agent contact flags");
    a.rays[i] = r.u32("agent rays");
    active[i] = std::uint8_t(r.boolean("agent active"));
  }
  std::size_t at = r.offset();
  // Per group at least its trail (count, ring, two sequence numbers), leader and two flags: a
  // count the bytes cannot hold is refused before any trail is allocated.
  const std::size_t ring = std::size_t(std::max(params_.trail_capacity, 2));
  const std::size_t ng = r.count("group count", 8 + 16 * ring + 16 + 16 + 2);
  std::vector<Group> groups;
  for (std::size_t g = 0; g < ng; ++g) {
    Group gr{LeaderTrail(params_.trail_capacity, params_.trail_spacing), GroupDrive{}};
    gr.trail.load_state(r);
    at = r.offset();
    gr.drive.leader = r.vec2("group leader");
    if (!std::isfinite(gr.drive.leader.x) || !std::isfinite(gr.drive.leader.y))
      r.fail("group leader position is not finite", at);
    if (gr.trail.empty()) r.fail("group trail is empty", at);
    gr.drive.standing = r.boolean("group standing");
    if (r.boolean("group looks at")) gr.drive.look_at = r.vec3("group look-at point");
    groups.push_back(std::move(gr));
  }
  for (std::size_t i = 0; i < n; ++i)
    if (a.group[i] < 0 || std::size_t(a.group[i]) >= ng)
      r.fail("agent " + std::to_string(i) + " is in group " + std::to_string(a.group[i]) + " of " +
                 std::to_string(ng),
             group_at[i]);
  const StepStats last = read_stats(r);
  const StepStats total = read_stats(r);
  at = r.offset();
  const double time = r.f64("crowd time");
  if (!std::isfinite(time)) r.fail("crowd time is not finite", at);
  a_ = std::move(a);
  next_ = AgentArrays{};
  active_ = std::move(active);
  groups_ = std::move(groups);
  last_ = last;
  total_ = total;
  time_ = time;
}

void CrowdCore::set_interest_gradient(int group, std::function<glm::dvec2(glm::dvec2)> gradient) {
  if (group < 0 || group >= int(groups_.size()))
    throw Error("crowd: set_interest_gradient: unknown group " + std::to_string(group));
  groups_[std::size_t(group)].drive.interest_gradient = std::move(gradient);
}

std::string CrowdCore::state_hash() const {
  std::vector<std::uint8_t> bytes;
  for (const auto* v : {&a_.x, &a_.y, &a_.vx, &a_.vy, &a_.heading}) {
    const auto* b = reinterpret_cast<const std::uint8_t*>(v->data());
    bytes.insert(bytes.end(), b, b + v->size() * sizeof(double));
  }
  return sha256_hex(bytes);
}

// ---------------------------------------------------------------------------------------------
// The per-agent kernel: reads only `a` (frozen), writes slot i of `n`. One agent's substep is a
// sequence of named phases (as RVO2's Agent: computeNeighbors, computeNewVelocity, update):
//
//   neighbours     the most pressing people and the nearest group mates      -> Scratch
//   leader_target  the newest leader position on the trail the agent can see -> AgentWork
//   people_forces  E_C of people, the contacts that limit the move, relax    -> AgentWork
//   wall_forces    E_C of walls and pedestals (a ray fan)                    -> AgentWork
//   drive_forces   E_L (leader), E_F and E_V (group mates), E_I (interest)    -> AgentWork
//   integrate      caps and the paper's integrator, cut by the contact limits -> AgentWork
//   swept_clip     the swept check against obstacles, and the step's chord   -> AgentWork
//   commit         the heading, then slot i of `n`
//
// Every phase reads the frozen state and what the phases before it wrote; only commit writes
// slot i of `n` (the contact flags excepted, set where the contact arises). The forces add up
// in one order (people, walls, leader, mates, interest), the same every run.

// One agent's working state through the phases of one substep.
struct AgentWork {
  glm::dvec2 p, v;         // frozen position (m) and velocity (m/s)
  std::uint32_t rays = 0;  // rays cast
  // leader_target
  std::uint64_t seq = 0;   // the trail position aimed at
  glm::dvec2 target{0.0};  // where E_L pulls, m
  // people_forces, wall_forces, drive_forces
  glm::dvec2 F{0.0};        // -grad E, m/s^2 (capped by integrate)
  glm::dvec2 relax{0.0};    // overlap relaxation, m
  glm::dvec2 impulse{0.0};  // inelastic contact change of velocity, m/s
  bool blocked = false;     // touching someone between the agent and its target
  bool oncoming = false;    // ... who walks towards the agent
  // Contacts that limit this substep's move: unit direction towards the person and how far
  // the move may go along it (the gap plus what that person's own motion clears), m.
  glm::dvec2 limit_n[kMaxSelected];
  double limit_s[kMaxSelected];
  int limits = 0;
  // integrate, swept_clip
  glm::dvec2 x1{0.0}, v1{0.0};  // position and velocity at the end of the substep
};

// The per-agent constants of the neighbour search.
struct NeighbourQuery {
  double px, py, vx, vy;  // the agent's frozen position (m) and velocity (m/s)
  std::uint32_t self;     // its index
  int group;
  bool flocking;       // mates are searched
  glm::dvec2 fwd;      // unit heading (flocking only), for the field of view
  double nr2, fr2;     // neighbour_range^2, flock_range^2, m^2
  double closing_max;  // closing speed bound of any pair with this agent, m/s
  double key_cutoff;   // alpha = 0 beyond this time to impact, s
  double two_r, r2x4;  // 2r (m), 4r^2 (m^2)
  double block2;       // (2r + kBlockGap)^2, enlarged (see neighbours), m^2
};

struct StepKernel {
  using Scratch = CrowdCore::Impl::Scratch;
  const CrowdCore& core;
  const CrowdCore::Impl& impl;
  const CrowdParams& P;
  const AgentArrays& a;
  AgentArrays& n;
  double dt;
  // Gains limited for stability at this dt (see the constants above).
  double gamma, k_contact, delta, psi;
  double cos_half;                     // cos of half the field of view
  bool first;                          // first substep of the step
  const std::vector<double>& step_x0;  // positions at the start of the step
  const std::vector<double>& step_y0;

  // Whether a kinematic person's disc is across the sight line (out of line: rare).
  [[gnu::noinline]] bool kinematic_hides(glm::dvec2 from, glm::dvec2 to) const {
    for (std::size_t k = 0; k < impl.kin_p.size(); ++k)
      if (segment_hits_disc(from, to, impl.kin_p[k], core.kinematic_[k].radius)) return true;
    return false;
  }

  [[gnu::always_inline]] bool visible(glm::dvec2 from, glm::dvec2 to, std::uint32_t& rays,
                                      Scratch& s) const {
    ++rays;
    // Kinematic people block sight like walls (none in scenes without placed people).
    if (!impl.kin_p.empty() && kinematic_hides(from, to)) return false;
    if (P.profile_embree) {
      const auto t0 = std::chrono::steady_clock::now();
      const bool occ =
          core.rays().occluded(glm::dvec3(from, P.eye_height), glm::dvec3(to, P.eye_height));
      s.embree_seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return !occ;
    }
    return !core.rays().occluded(glm::dvec3(from, P.eye_height), glm::dvec3(to, P.eye_height));
  }

  void run(std::size_t i, Scratch& s, const std::vector<std::uint8_t>& active) const {
    // Copy the frozen slot; inactive agents are carried over unchanged.
    n.x[i] = a.x[i], n.y[i] = a.y[i], n.vx[i] = a.vx[i], n.vy[i] = a.vy[i];
    n.heading[i] = a.heading[i], n.ax[i] = 0, n.ay[i] = 0, n.trail_seq[i] = a.trail_seq[i];
    // Contact flags and ray counts add up over the substeps of a step.
    n.contact[i] = first ? 0 : a.contact[i], n.rays[i] = first ? 0 : a.rays[i];
    if (!active[i]) return;
    AgentWork w;
    w.p = glm::dvec2(a.x[i], a.y[i]);
    w.v = glm::dvec2(a.vx[i], a.vy[i]);
    neighbours(i, w, s);
    leader_target(i, w, s);
    people_forces(i, w, s);
    wall_forces(i, w, s);
    drive_forces(i, w, s);
    integrate(i, w);
    swept_clip(i, w);
    commit(i, w);
  }

  // Phase neighbours. Reads the frozen grid (impl's cell-ordered copies) and a.group[i],
  // a.heading[i]; writes s.people (the max_neighbours most pressing people within
  // neighbour_range, see the priority in scan_block; aux: centre distance), s.mates (the nearest
  // max_mates group mates within flock_range and the field of view) and s.candidates. Both are
  // ordered by (key, tie, index) by bounded insertion, so the order never depends on the
  // grid's scan order.
  [[gnu::always_inline]] void neighbours(std::size_t i, const AgentWork& w, Scratch& s) const {
    const double r = P.radius;
    NeighbourQuery q;
    q.px = w.p.x, q.py = w.p.y, q.vx = w.v.x, q.vy = w.v.y;
    q.self = std::uint32_t(i);
    q.group = a.group[i];
    q.nr2 = P.neighbour_range * P.neighbour_range;
    q.fr2 = P.flock_range * P.flock_range;
    q.flocking = P.max_mates > 0 && (P.flock_gain > 0 || P.match_gain > 0);
    q.fwd =
        q.flocking ? glm::dvec2(det::cos(a.heading[i]), det::sin(a.heading[i])) : glm::dvec2(0.0);
    s.people.reset(P.max_neighbours);
    s.people.hash_ties = true;
    s.mates.reset(q.flocking ? P.max_mates : 0);
    q.closing_max = std::sqrt(w.v.x * w.v.x + w.v.y * w.v.y) + impl.max_frozen_speed;
    q.key_cutoff = kAlphaCutoff * P.collision_tau;
    q.two_r = 2 * r, q.r2x4 = 4 * r * r;
    // Enlarged so that d2 > block2 implies gap >= kBlockGap.
    q.block2 = (q.two_r + kBlockGap) * (q.two_r + kBlockGap) * (1 + kKeyBoundMargin);
    const std::int64_t cx = floor_to_int((w.p.x - impl.gx0) / impl.cell);
    const std::int64_t cy = floor_to_int((w.p.y - impl.gy0) / impl.cell);
    std::uint64_t examined = 0;
    // Rings of cells around the agent's cell, each gathered as runs of the cell-ordered copies,
    // then scanned a block at a time; the search stops at the first ring that cannot matter.
    for (int ring = 0; ring <= impl.rings; ++ring) {
      if (ring > 0 && search_done(q, (ring - 1) * impl.cell, s)) break;
      std::uint32_t run_begin[kMaxRunsPerRing], run_end[kMaxRunsPerRing];
      const int runs = ring_runs(ring, cx, cy, run_begin, run_end);
      for (int k = 0; k < runs; ++k)
        for (std::uint32_t kb = run_begin[k]; kb < run_end[k]; kb += kScanBlock) {
          const std::uint32_t ke = std::min<std::uint32_t>(run_end[k], kb + kScanBlock);
          examined += ke - kb;
          scan_block(q, kb, ke, s);
        }
    }
    examined -= 1;  // the agent itself (always in ring 0)
    s.candidates += examined;
  }

  // Whether a ring whose agents are all at least L (m) away can be skipped, and the search
  // end: it can still matter only if L is within a range and a candidate there could be
  // offered and beat a full selection's worst key: people's keys are >= (L - 2r) /
  // closing_max, mates' are >= L^2. Reads s.people, s.mates.
  [[gnu::always_inline]] bool search_done(const NeighbourQuery& q, double L,
                                          const Scratch& s) const {
    bool need_people = L <= P.neighbour_range;
    if (need_people && !P.exhaustive_neighbour_search && L >= q.two_r + kBlockGap) {
      const double bound = (L - q.two_r) / q.closing_max * (1 - kKeyBoundMargin);
      need_people = !(bound > q.key_cutoff) && !(s.people.full() && bound > s.people.worst());
    }
    const bool need_mates =
        q.flocking && L <= P.flock_range &&
        (P.exhaustive_neighbour_search || !(s.mates.full() && L * L > s.mates.worst()));
    return !need_people && !need_mates;
  }

  // Ring `ring` around cell (cx, cy), the cells at Chebyshev distance ring (all at least ring -
  // 1 cells away), as runs [run_begin, run_end) of the cell-ordered copies: a run is a row
  // segment of cells, contiguous in memory. Returns the number of runs (<= kMaxRunsPerRing).
  [[gnu::always_inline]] int ring_runs(int ring, std::int64_t cx, std::int64_t cy,
                                       std::uint32_t* run_begin, std::uint32_t* run_end) const {
    const std::uint32_t* start = impl.cell_start.data();
    const std::int64_t ncx = impl.ncx, ncy = impl.ncy;
    int runs = 0;
    auto add_run = [&](std::int64_t row, std::int64_t xa, std::int64_t xb) {
      if (row < 0 || row >= ncy) return;
      xa = std::max<std::int64_t>(xa, 0), xb = std::min<std::int64_t>(xb, ncx - 1);
      if (xa > xb) return;
      const std::uint32_t k0 = start[row * ncx + xa], k1 = start[row * ncx + xb + 1];
      if (k0 < k1) run_begin[runs] = k0, run_end[runs] = k1, ++runs;
    };
    if (ring == 0) {
      add_run(cy, cx, cx);
    } else {
      add_run(cy - ring, cx - ring, cx + ring);
      add_run(cy + ring, cx - ring, cx + ring);
      for (std::int64_t row = cy - ring + 1; row <= cy + ring - 1; ++row) {
        add_run(row, cx - ring, cx - ring);
        add_run(row, cx + ring, cx + ring);
      }
    }
    return runs;
  }

  // Slots [kb, ke) of the cell-ordered copies, in two passes: a branch-free pass keeps the
  // slots that can matter (people within range and overlapping or approaching; mates within
  // range), then the survivors are ranked into s.people and s.mates. (The conditions are coin
  // flips in a crowd: as branches they would be mispredicted about half the time.)
  [[gnu::always_inline]] void scan_block(const NeighbourQuery& q, std::uint32_t kb,
                                         std::uint32_t ke, Scratch& s) const {
    const double *qx = impl.cx.data(), *qy = impl.cy.data(), *qvx = impl.cvx.data(),
                 *qvy = impl.cvy.data();
    const std::uint32_t* qj = impl.cell_items.data();
    const std::int32_t* qg = impl.cgroup.data();
    const double px = q.px, py = q.py, vx = q.vx, vy = q.vy;
    const std::uint32_t self = q.self;
    Nearest& people = s.people;
    Nearest& mates = s.mates;
    std::uint32_t pk[kScanBlock], mk[kScanBlock];
    double pd2[kScanBlock], ptw[kScanBlock];  // d2 and towards of the kept slots
    int np = 0, nm = 0;
    // (The agent itself passes, at distance 0: it is skipped below.)
    for (std::uint32_t k = kb; k < ke; ++k) {
      const double dx = qx[k] - px, dy = qy[k] - py;
      const double d2 = dx * dx + dy * dy;
      const double towards = (qvx[k] - vx) * -dx + (qvy[k] - vy) * -dy;  // closing * dist
      pk[np] = k, pd2[np] = d2, ptw[np] = towards;
      np += int((d2 <= q.nr2) & ((d2 < q.r2x4) | (towards > 0)));
    }
    if (q.flocking)
      for (std::uint32_t k = kb; k < ke; ++k) {
        const double dx = qx[k] - px, dy = qy[k] - py;
        mk[nm] = k;
        nm += int((dx * dx + dy * dy <= q.fr2) & (qg[k] == q.group) & (qj[k] != self));
      }
    for (int t = 0; t < np; ++t) {
      const std::uint32_t k = pk[t];
      if (qj[k] == self) continue;
      const double d2 = pd2[t], towards = ptw[t];
      // Priority: overlapping people first (deepest first), then by time to impact; people
      // neither overlapping nor approaching exert no force and are skipped (pass one), so the
      // max_neighbours slots go to those that matter (a fast approacher beats a close
      // bystander). Nor are those beyond the alpha cutoff that are not touching: they exert
      // nothing either. Ties (equal keys) are broken by a hash of the pair, not by index, so
      // two agents at the same point rank the others differently and cannot move in lockstep.
      //
      // Without a square root first: a candidate not touching (gap >= kBlockGap) whose key
      // exceeds K (the cutoff, or a full selection's worst if lower) is not wanted. key > K
      // <=> d2 - K towards > 2r dist; the margins make this test reject only what the exact
      // test below rejects.
      if (d2 > q.block2 && !P.exhaustive_neighbour_search) {
        const double K = people.full() ? std::min(q.key_cutoff, people.worst()) : q.key_cutoff;
        const double A = d2 - K * towards;
        if (A > 0 && A * A > q.r2x4 * d2 * (1 + kKeyBoundMargin)) continue;
      }
      const double dist = std::sqrt(d2);
      const double gap = dist - q.two_r;
      const double key = dist == 0 ? -1e300 : (gap < 0 ? gap - 1.0 : gap / (towards / dist));
      if ((key <= q.key_cutoff || gap < kBlockGap) && people.wants(key)) {
        const std::uint32_t j = qj[k];
        const std::uint32_t lo = std::min(self, j), hi = std::max(self, j);
        people.offer(key, (std::uint64_t(lo) << 32) | hi, j, dist);
      }
    }
    for (int t = 0; t < nm; ++t) {
      const std::uint32_t k = mk[t];
      const double dx = qx[k] - px, dy = qy[k] - py;
      const double d2 = dx * dx + dy * dy;
      if (d2 == 0 || dx * q.fwd.x + dy * q.fwd.y >= cos_half * std::sqrt(d2))
        mates.offer(d2, qj[k], qj[k]);
    }
  }

  // Phase leader_target (the E_L target; its force is drive_forces'). Reads the group's trail
  // and drive, a.trail_seq[i], a.ox[i], a.oy[i], w.p, w.v; casts occlusion rays. Writes w.seq
  // (the newest remembered leader position the agent can see), w.target and w.rays.
  [[gnu::always_inline]] void leader_target(std::size_t i, AgentWork& w, Scratch& s) const {
    const glm::dvec2 p = w.p, v = w.v;
    const auto& trail = core.trail(a.group[i]);
    const auto& drive = core.drive(a.group[i]);
    std::uint64_t seq = std::clamp(a.trail_seq[i], trail.oldest_seq(), trail.newest_seq());
    const std::uint64_t newest = trail.newest_seq();
    // Bisection (trail_probes rays) between a position kept (seen) and a newer hidden one: the
    // newest position found visible.
    auto bisect_visible = [&](std::uint64_t seen, std::uint64_t hidden) {
      for (int k = 0; k < P.trail_probes; ++k) {
        const std::uint64_t mid = seen + (hidden - seen) / 2;
        if (mid == seen) break;
        if (visible(p, trail.at(mid), w.rays, s))
          seen = mid;
        else
          hidden = mid;
      }
      return seen;
    };
    if (seq != newest)
      seq = visible(p, trail.at(newest), w.rays, s) ? newest : bisect_visible(seq, newest);
    // Stuck (slower than heading_speed, target not reached) without having moved the target
    // on: if the target itself is hidden now (the agent was pushed away from the opening it saw
    // it through, and pulls at it through a wall), the most recent remembered position it can
    // see is an older one. Look back 1, 2, 4, ... positions (at most kBackProbes rays), then
    // bisect towards the newest visible (trail_probes rays); none visible: keep the memory.
    if (v.x * v.x + v.y * v.y < P.heading_speed * P.heading_speed &&
        seq == std::clamp(a.trail_seq[i], trail.oldest_seq(), newest) &&
        geo::length(trail.at(seq) - p) > P.trail_reach && !visible(p, trail.at(seq), w.rays, s)) {
      std::uint64_t hidden = seq, seen = seq, back = 1;
      for (int k = 0; k < kBackProbes && hidden > trail.oldest_seq(); ++k, back *= 2) {
        const std::uint64_t older = hidden - std::min(back, hidden - trail.oldest_seq());
        if (visible(p, trail.at(older), w.rays, s)) {
          seen = older;
          break;
        }
        hidden = older;
      }
      if (seen != seq) seq = bisect_visible(seen, hidden);
    }
    while (seq < newest && geo::length(trail.at(seq) - p) < P.trail_reach) ++seq;
    w.seq = seq;
    w.target = trail.at(seq);
    if (drive.standing && seq == newest) w.target += glm::dvec2(a.ox[i], a.oy[i]);
  }

  // Phase people_forces (E_C, people: discs of radius r). Reads s.people and those people's
  // frozen a.x, a.y, a.vx, a.vy, a.id; w.p, w.v, w.target. Writes w.F (contact springs, then
  // the capped avoidance), w.relax, w.impulse, w.blocked, w.oncoming and the move limits
  // w.limit_n, w.limit_s, w.limits. n_o is the contact normal predicted at the time of impact,
  // tilted to the agent's right of the relative motion (both sides keep right, so head-on
  // pairs pass instead of pushing each other back).
  [[gnu::always_inline]] void people_forces(std::size_t i, AgentWork& w, const Scratch& s) const {
    const double r = P.radius;
    const glm::dvec2 p = w.p, v = w.v;
    const glm::dvec2 to_target = w.target - p;
    const double reach_per_step = 2 * P.max_speed * dt;  // largest closing of a pair, m
    const Nearest& people = s.people;
    // Accumulated in locals (registers), stored once at the end.
    glm::dvec2 F = w.F, relax = w.relax, impulse = w.impulse, avoid(0.0);
    bool blocked = w.blocked, oncoming = w.oncoming;
    int limits = w.limits;
    for (int q = 0; q < people.n; ++q) {
      const std::uint32_t j = people.j[q];
      const glm::dvec2 pj(a.x[j], a.y[j]), vj(a.vx[j], a.vy[j]);
      const glm::dvec2 d = p - pj;
      const double dist = people.aux[q];  // |d|, from the neighbour search
      glm::dvec2 dh;
      if (dist > 0) {
        dh = d / dist;
      } else {
        // Same point: a direction from the pair's ids, opposite for the two agents.
        const std::uint32_t lo = std::min(a.id[i], a.id[j]), hi = std::max(a.id[i], a.id[j]);
        const double ang =
            double(mix64((std::uint64_t(lo) << 32) | hi) >> 11) * 0x1.0p-53 * 2 * kPi;
        dh = glm::dvec2(det::cos(ang), det::sin(ang)) * (a.id[i] == lo ? 1.0 : -1.0);
      }
      const double gap = dist - 2 * r;
      if (gap < reach_per_step) {
        w.limit_n[limits] = -dh;
        w.limit_s[limits] = std::max(gap, 0.0) + std::max(0.0, -geo::dot(vj, dh)) * dt;
        ++limits;
      }
      // Touching someone who stands between this agent and its target: it stops pushing; if
      // that one walks towards this agent (head-on), both step to their right.
      if (gap < kBlockGap && geo::dot(pj - p, to_target) > 0) {
        blocked = true;
        if (geo::dot(vj, d) > 0) oncoming = true;
      }
      if (gap < 0) {
        F += dh * (k_contact * -gap);
        relax += dh * (kRelaxShare * -gap);
        // Inelastic contact: this agent takes its half of the closing relative velocity.
        const double closing = -geo::dot(v - vj, dh);
        if (closing > 0) impulse += dh * (0.5 * closing);
      }
      avoid_person(d, dist, dh, v - vj, gap, avoid);
    }
    // Kinematic people (placed people the crowd does not move), out of line: scenes without
    // them pay one size test.
    if (!impl.kin_p.empty())
      kinematic_forces(i, w, p, v, to_target, F, relax, impulse, avoid, blocked, oncoming, limits);
    // The people part of E_C is at most as strong as one obstacle at impact (the paper's
    // "nearest object"): many approaching people do not add up to a shove.
    const double al = geo::length(avoid);
    const double cap = kAvoidCapFactor * P.collision_gain;
    F += al > cap ? avoid * (cap / al) : avoid;
    w.F = F, w.relax = relax, w.impulse = impulse;
    w.blocked = blocked, w.oncoming = oncoming;
    w.limits = limits;
  }

  // The predictive part of E_C for one person (another visitor or a kinematic person): from
  // the relative position d (dist = |d|, dh its direction), the relative velocity u and the
  // gap between the bodies (m), the time to impact t_o and the push n_o away from the
  // predicted impact point, biased to pass on the right; added to `avoid` (1/s^2).
  [[gnu::always_inline]] void avoid_person(glm::dvec2 d, double dist, glm::dvec2 dh, glm::dvec2 u,
                                           double gap, glm::dvec2& avoid) const {
    const double t_o = dist > 0 ? impact_time(d, dist, u, gap) : impact_time(dh, 1.0, u, gap);
    const double alpha = strength(t_o, P.collision_gain, P.collision_tau);
    if (!(alpha > 0)) return;
    const glm::dvec2 c = d + u * t_o;  // relative position at the predicted impact
    const double cl = geo::length(c);
    glm::dvec2 no = cl > 0 ? c / cl : dh;
    const double ul = geo::length(u);
    if (ul > 0) no += glm::dvec2(u.y, -u.x) * (P.pass_right_bias / ul);
    const double nl = geo::length(no);
    if (nl > 0) avoid += no * (alpha / nl);
  }

  // people_forces' part for the kinematic people: the same terms as for another visitor, but
  // this agent alone gives way: the whole overlap is relaxed and the whole closing velocity
  // removed. Adds to the accumulators people_forces passes.
  [[gnu::noinline]] void kinematic_forces(std::size_t i, AgentWork& w, glm::dvec2 p, glm::dvec2 v,
                                          glm::dvec2 to_target, glm::dvec2& F, glm::dvec2& relax,
                                          glm::dvec2& impulse, glm::dvec2& avoid, bool& blocked,
                                          bool& oncoming, int& limits) const {
    const double r = P.radius;
    for (std::size_t k = 0; k < impl.kin_p.size(); ++k) {
      const KinematicPerson& kp = core.kinematic_[k];
      const glm::dvec2 pj = impl.kin_p[k], vj = kp.velocity;
      const glm::dvec2 d = p - pj;
      const double d2 = geo::dot(d, d);
      if (d2 > P.neighbour_range * P.neighbour_range) continue;
      const double dist = std::sqrt(d2);
      glm::dvec2 dh;
      if (dist > 0) {
        dh = d / dist;
      } else {
        const double ang =
            double(mix64((std::uint64_t(a.id[i]) << 32) | kp.id) >> 11) * 0x1.0p-53 * 2 * kPi;
        dh = glm::dvec2(det::cos(ang), det::sin(ang));
      }
      const double gap = dist - (r + kp.radius);
      if (gap < (P.max_speed + geo::length(vj)) * dt && limits < kMaxSelected) {
        w.limit_n[limits] = -dh;
        w.limit_s[limits] = std::max(gap, 0.0) + std::max(0.0, -geo::dot(vj, dh)) * dt;
        ++limits;
      }
      if (gap < kBlockGap && geo::dot(pj - p, to_target) > 0) {
        blocked = true;
        if (geo::dot(vj, d) > 0) oncoming = true;
      }
      if (gap < 0) {
        F += dh * (k_contact * -gap);
        relax += dh * -gap;
        const double closing = -geo::dot(v - vj, dh);
        if (closing > 0) impulse += dh * closing;
      }
      avoid_person(d, dist, dh, v - vj, gap, avoid);
    }
  }

  // Phase wall_forces (E_C, walls and pedestals): a fan of rays at ray_height, cast only when
  // an obstacle is near (2-D broad phase). n_o is the hit normal, the gap is the perpendicular
  // distance to the hit plane less r; no force when not closing in on the plane. Reads the
  // obstacle map, the ray scene, a.heading[i], w.p, w.v; adds to w.F and w.rays.
  [[gnu::always_inline]] void wall_forces(std::size_t i, AgentWork& w, Scratch& s) const {
    const double r = P.radius;
    const glm::dvec2 p = w.p, v = w.v;
    if (!core.obstacles().any_near(p, P.wall_ray_length + r)) return;
    const double sp = geo::length(v);
    const double base = sp > kFanSpeed ? det::atan2(v.y, v.x) : a.heading[i];
    glm::dvec2 seen_n[64];
    double seen_gap[64];
    int seen = 0;
    for (int k = 0; k < P.wall_rays; ++k) {
      const double off =
          P.wall_rays == 1 ? 0.0 : P.wall_ray_spread * (2.0 * k / (P.wall_rays - 1) - 1.0);
      const double ang = base + off;
      const glm::dvec3 dir(det::cos(ang), det::sin(ang), 0.0);
      // Only obstacles on the body's course count: a side ray is as long as its lateral
      // offset from the line of motion stays within r + kWallLateralMargin.
      const double so = std::abs(det::sin(off));
      const double tmax = so > 0 ? std::min(P.wall_ray_length + r, (r + kWallLateralMargin) / so)
                                 : P.wall_ray_length + r;
      ++w.rays;
      std::optional<RayHit> hit;
      if (P.profile_embree) {
        const auto t0 = std::chrono::steady_clock::now();
        hit = core.rays().intersect(glm::dvec3(p, P.ray_height), dir, tmax);
        s.embree_seconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      } else {
        hit = core.rays().intersect(glm::dvec3(p, P.ray_height), dir, tmax);
      }
      if (!hit) continue;
      glm::dvec2 nh(hit->normal.x, hit->normal.y);
      const double nl = geo::length(nh);
      if (nl < kMinWallNormalXY) continue;
      nh /= nl;
      const double perp = hit->distance * std::abs(dir.x * nh.x + dir.y * nh.y);
      const double gap = perp - r;
      bool dup = false;
      for (int q = 0; q < seen; ++q)
        if (geo::dot(seen_n[q], nh) > kSamePlaneCos && std::abs(seen_gap[q] - gap) < kSamePlaneGap)
          dup = true;
      if (dup) continue;
      seen_n[seen] = nh;
      seen_gap[seen] = gap;
      ++seen;
      const double t_o = time_to_impact(nh, v, gap);
      w.F += nh * collision_strength(t_o, P.collision_gain, P.collision_tau);
    }
  }

  // Phase drive_forces: E_L (the pull to w.target, weaker when blocked, with a step aside when
  // oncoming), E_F and E_V over the visible group mates (s.mates: field of view, then an
  // occlusion ray each), E_I (the group's dominant interest field, a unit-gradient pull).
  // Reads a.pref_speed[i], the mates' frozen a.x, a.y, a.vx, a.vy, the group's drive, w.p, w.v,
  // w.target, w.blocked, w.oncoming; adds to w.F and w.rays.
  [[gnu::always_inline]] void drive_forces(std::size_t i, AgentWork& w, Scratch& s) const {
    const glm::dvec2 p = w.p, v = w.v;
    {
      glm::dvec2 e = w.target - p;
      const double el = geo::length(e);
      const double d_sat = a.pref_speed[i] * gamma / delta;  // terminal speed = v_pref
      if (el > d_sat) e *= d_sat / el;
      w.F += e * (w.blocked ? delta * kBlockedPull : delta) - v * gamma;
      if (w.oncoming) w.F += glm::dvec2(e.y, -e.x) * (delta * kSidestepPull);
    }
    const Nearest& mates = s.mates;
    if (mates.n > 0) {
      glm::dvec2 cm(0.0), vm(0.0);
      int count = 0;
      for (int q = 0; q < mates.n; ++q) {
        const std::uint32_t j = mates.j[q];
        const glm::dvec2 pj(a.x[j], a.y[j]);
        if (!visible(p, pj, w.rays, s)) continue;
        cm += pj;
        vm += glm::dvec2(a.vx[j], a.vy[j]);
        ++count;
      }
      if (count > 0) {
        cm /= double(count);
        vm /= double(count);
        const glm::dvec2 e = cm - p;
        const double el = geo::length(e);
        if (el > P.flock_min_distance) w.F += e * (P.flock_gain * (el - P.flock_min_distance) / el);
        w.F += (vm - v) * psi;
      }
    }
    const auto& drive = core.drive(a.group[i]);
    if (drive.interest_gradient && P.interest_gain > 0) {
      const glm::dvec2 gr = drive.interest_gradient(p);
      const double gl = geo::length(gr);
      if (gl > 0 && std::isfinite(gl)) w.F += gr * (P.interest_gain / gl);
    }
  }

  // Phase integrate: |F| capped at max_accel (w.F in place), then the paper's integrator x1 = p
  // + v dt + F dt^2 / 2, v1 = v + F dt; the move cut by the contact limits, the contact
  // impulse added (contact flag 2), |v1| capped at max_speed, the relaxation (capped, w.relax
  // in place) added. Reads w.p, w.v, w.limit_*, w.impulse; writes w.x1, w.v1, n.contact[i].
  [[gnu::always_inline]] void integrate(std::size_t i, AgentWork& w) const {
    const double r = P.radius;
    const glm::dvec2 p = w.p, v = w.v;
    glm::dvec2& F = w.F;
    const double fl = geo::length(F);
    if (!(fl <= P.max_accel))
      F = fl > 0 && std::isfinite(fl) ? F * (P.max_accel / fl) : glm::dvec2(0.0);
    glm::dvec2 x1 = p + v * dt + F * (0.5 * dt * dt);
    // Nobody walks into someone: the move's part towards a near person is cut to the gap plus
    // what that person's own motion (frozen velocity) clears, so pushing crowds do not deepen
    // their overlaps. Projections one constraint after another, twice (a jam has several).
    if (w.limits > 0) {
      glm::dvec2 mv = x1 - p;
      for (int pass = 0; pass < 2; ++pass)
        for (int q = 0; q < w.limits; ++q) {
          const double along = geo::dot(mv, w.limit_n[q]);
          if (along > w.limit_s[q]) mv -= w.limit_n[q] * (along - w.limit_s[q]);
        }
      x1 = p + mv;
    }
    glm::dvec2 v1 = v + F * dt;
    if (w.impulse.x != 0 || w.impulse.y != 0) {
      v1 += w.impulse;
      n.contact[i] |= 2;
    }
    const double vl = geo::length(v1);
    if (vl > P.max_speed) v1 *= P.max_speed / vl;
    glm::dvec2& relax = w.relax;
    const double rl = geo::length(relax);
    if (rl > kRelaxMaxOfRadius * r) relax *= kRelaxMaxOfRadius * r / rl;
    x1 += relax;
    w.x1 = x1;
    w.v1 = v1;
  }

  // Phase swept_clip, the swept guarantee: the move from w.p to w.x1 clipped against the
  // obstacles (clip_move); on contact no velocity into the obstacle(s) touched (contact flag
  // 1). Over substeps, the chord from where the step began must stay clear too (a bent path
  // around a corner can be clear while its chord is not); staying put always is. Reads w.p,
  // step_x0[i], step_y0[i]; updates w.x1 and w.v1; writes n.contact[i].
  [[gnu::always_inline]] void swept_clip(std::size_t i, AgentWork& w) const {
    const double r = P.radius;
    const glm::dvec2 p = w.p;
    ObstacleMap::Clip clip = core.obstacles().clip_move(p, w.x1, r, P.wall_epsilon);
    if (clip.contact) {
      // Inelastic wall contact: two passes settle a corner (the second normal's removal may
      // point the velocity into the first again).
      for (int pass = 0; pass < 2; ++pass)
        for (const glm::dvec2& nrm : {clip.normal, clip.normal2}) {
          const double into = geo::dot(w.v1, nrm);
          if (into < 0) w.v1 -= nrm * into;
        }
      n.contact[i] |= 1;
    }
    if (!first) {
      const glm::dvec2 s0(step_x0[i], step_y0[i]);
      if (clip.position != p &&
          !core.obstacles().chord_clear(s0, clip.position, r, P.wall_epsilon)) {
        clip.position = p;
        n.contact[i] |= 1;
      }
    }
    w.x1 = clip.position;
  }

  // Phase commit: the heading turns (at most turn_rate) along the motion, or towards what a
  // standing agent looks at; then slot i of `n` gets w's position, velocity, heading, force,
  // trail position and rays. Reads a.heading[i], the group's drive, w.
  [[gnu::always_inline]] void commit(std::size_t i, const AgentWork& w) const {
    const auto& drive = core.drive(a.group[i]);
    const glm::dvec2 p = w.p, v1 = w.v1;
    double h = a.heading[i];
    double want = h;
    const double sp1 = geo::length(v1);
    if (sp1 > P.heading_speed)
      want = det::atan2(v1.y, v1.x);
    else if (drive.standing && drive.look_at)
      want = det::atan2(drive.look_at->y - p.y, drive.look_at->x - p.x);
    const double turn = std::clamp(wrap_angle(want - h), -P.turn_rate * dt, P.turn_rate * dt);
    h = wrap_angle(h + turn);

    n.x[i] = w.x1.x;
    n.y[i] = w.x1.y;
    n.vx[i] = v1.x;
    n.vy[i] = v1.y;
    n.heading[i] = h;
    n.ax[i] = w.F.x;
    n.ay[i] = w.F.y;
    n.trail_seq[i] = w.seq;
    n.rays[i] += w.rays;
  }
};

void CrowdCore::step(double dt, int threads) {
  if (!(dt > 0) || !std::isfinite(dt))
    throw Error("crowd: step: dt = " + std::to_string(dt) + " s is not finite and > 0");
  if (threads < 1)
    throw Error("crowd: step: threads = " + std::to_string(threads) + " must be >= 1");
  // Substeps: nobody travels more than kSubstepTravel radii in one, whatever dt is.
  const double h_max = kSubstepTravel * params_.radius / params_.max_speed;
  const double parts = std::ceil(dt / h_max);
  const int n = parts > kMaxSubsteps ? kMaxSubsteps : std::max(1, int(parts));
  last_ = StepStats{};
  if (n > 1) impl_->step_x0 = a_.x, impl_->step_y0 = a_.y;
  for (int k = 0; k < n; ++k) substep(dt / n, threads, k == 0, dt * k / n);
  for (std::size_t i = 0; i < a_.size(); ++i)
    if (active_[i]) {
      ++last_.agent_steps;
      last_.rays += a_.rays[i];
      last_.contacts += a_.contact[i] & 1u;
    }
  time_ += dt;
  total_.agent_steps += last_.agent_steps;
  total_.rays += last_.rays;
  total_.contacts += last_.contacts;
  total_.embree_seconds += last_.embree_seconds;
  total_.candidates += last_.candidates;
}

void CrowdCore::substep(double dt, int threads, bool first, double since_start) {
  const std::size_t N = a_.size();
  Impl& im = *impl_;
  im.kin_p.resize(kinematic_.size());
  for (std::size_t k = 0; k < kinematic_.size(); ++k)
    im.kin_p[k] = kinematic_[k].position + kinematic_[k].velocity * since_start;

  // Phase 0: neighbour grid of the frozen state, sorted by (cell, agent).
  const double range = std::max(params_.neighbour_range, params_.flock_range);
  double x0 = kInf, y0 = kInf, x1 = -kInf, y1 = -kInf;
  for (std::size_t i = 0; i < N; ++i)
    if (active_[i]) {
      x0 = std::min(x0, a_.x[i]), y0 = std::min(y0, a_.y[i]);
      x1 = std::max(x1, a_.x[i]), y1 = std::max(y1, a_.y[i]);
    }
  std::size_t active_count = 0;
  for (std::size_t i = 0; i < N; ++i) active_count += active_[i];
  im.cell = std::max(range / kCellsPerRange, 1e-3);
  im.gx0 = x0 <= x1 ? x0 : 0, im.gy0 = y0 <= y1 ? y0 : 0;
  // Bounded memory: cells grow (and rings shrink) when the crowd is sparse over a wide area.
  auto count_cells = [&](double c) {
    return x0 <= x1 ? (std::floor((x1 - x0) / c) + 1) * (std::floor((y1 - y0) / c) + 1) : 1.0;
  };
  while (count_cells(im.cell) > kCellsPerAgent * double(active_count) + kMinCells) im.cell *= 2;
  im.ncx = x0 <= x1 ? std::int64_t(std::floor((x1 - x0) / im.cell)) + 1 : 1;
  im.ncy = x0 <= x1 ? std::int64_t(std::floor((y1 - y0) / im.cell)) + 1 : 1;
  im.rings = int(std::ceil(range / im.cell));
  SYNMOV_INVARIANT(4 * im.rings <= kMaxRunsPerRing, "neighbour_ring_runs_fit");
  double v2max = 0;
  for (std::size_t i = 0; i < N; ++i)
    if (active_[i]) v2max = std::max(v2max, a_.vx[i] * a_.vx[i] + a_.vy[i] * a_.vy[i]);
  im.max_frozen_speed = std::sqrt(v2max);
  const std::size_t ncells = std::size_t(im.ncx * im.ncy);
  im.cell_start.assign(ncells + 1, 0);
  im.cell_of.resize(N);
  for (std::size_t i = 0; i < N; ++i)
    if (active_[i]) {
      // The kernel finds an agent's own cell the same way.
      const std::int64_t cx = floor_to_int((a_.x[i] - im.gx0) / im.cell);
      const std::int64_t cy = floor_to_int((a_.y[i] - im.gy0) / im.cell);
      im.cell_of[i] = std::uint32_t(cy * im.ncx + cx);
      ++im.cell_start[im.cell_of[i] + 1];
    }
  for (std::size_t c = 0; c < ncells; ++c) im.cell_start[c + 1] += im.cell_start[c];
  im.cell_items.resize(active_count);
  for (auto* v : {&im.cx, &im.cy, &im.cvx, &im.cvy}) v->resize(active_count);
  im.cgroup.resize(active_count);
  {
    std::vector<std::uint32_t>& fill = im.fill;
    fill.assign(im.cell_start.begin(), im.cell_start.end() - 1);
    for (std::size_t i = 0; i < N; ++i)
      if (active_[i]) {
        const std::uint32_t k = fill[im.cell_of[i]]++;
        im.cell_items[k] = std::uint32_t(i);
        im.cx[k] = a_.x[i], im.cy[k] = a_.y[i], im.cvx[k] = a_.vx[i], im.cvy[k] = a_.vy[i];
        im.cgroup[k] = a_.group[i];
      }
  }

  // Phase 1: every agent from the frozen state into next_.
  next_.resize(N);
  next_.pref_speed = a_.pref_speed;
  next_.ox = a_.ox;
  next_.oy = a_.oy;
  next_.group = a_.group;
  next_.id = a_.id;
  const double gamma = std::min(params_.damping, kMaxDampingDt / dt);
  StepKernel kernel{*this,
                    im,
                    params_,
                    a_,
                    next_,
                    dt,
                    gamma,
                    std::min(params_.contact_stiffness, kMaxContactDt2 / (dt * dt)),
                    std::min(params_.leader_stiffness, kMaxSpringDt2 / (dt * dt)),
                    std::min(params_.match_gain, kMaxDampingDt / dt),
                    det::cos(0.5 * params_.field_of_view),
                    first,
                    impl_->step_x0,
                    impl_->step_y0};
  if (im.scratch.size() < std::size_t(threads)) im.scratch.resize(std::size_t(threads));
  for (auto& s : im.scratch) s.embree_seconds = 0, s.candidates = 0;
  im.pool.run(threads, N, [&](std::size_t b, std::size_t e, int w) {
    auto& s = im.scratch[std::size_t(w)];
    for (std::size_t i = b; i < e; ++i) kernel.run(i, s, active_);
  });

  // Phase 2: commit.
  std::swap(a_, next_);
  for (const auto& s : im.scratch) {
    last_.embree_seconds += s.embree_seconds;
    last_.candidates += s.candidates;
  }
}

}  // namespace synmov::crowd
