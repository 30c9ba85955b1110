// Co-field crowd vs the reference crowd simulator RVO2 (ORCA) on its own scenario and units,
// plus a corridor counterflow and a bottleneck through a door (docs/crowd.md, "Benchmark").
//
// RVO2 cannot be built here (its code is not part of synmov), so its figures are the ones
// measured on this machine class and quoted in docs/crowd.md: circle scenario, radius 1.5,
// preferred speed 1, 10 neighbours, dt 0.25: 0.8 us per agent step on one thread (1.25 M
// agent-steps/s), 1.9 M with two; overlaps up to a third of a diameter in the central jam.
// The in-run baseline is the same co-field run on one thread (thread scaling and the
// bit-identity of 1- and 2-thread trajectories are reported beside it).
//
// Per scenario: agent-steps/s on 1 and 2 threads, rays per agent step, share of time inside
// Embree, minimum distance, overlap counts, time to goal, path-length ratio.
// SYNMOV_BENCH_QUICK=1 runs the small sizes only; arguments pick scenarios by name ("circle",
// "N=1000", "corridor"); --speed runs the timings only.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "bench_harness.h"
#include "synmov/crowd.h"

using namespace synmov::crowd;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRvoNsPerAgentStep1 = 800.0;  // RVO2, circle, 1 thread (quoted)
constexpr double kRvoAgentStepsPerS2 = 1.9e6;  // RVO2, circle, 2 threads (quoted)
constexpr double kRvoMaxOverlap = 1.0 / 3.0;   // RVO2 circle jam, share of a diameter (quoted)

struct Setup {
  std::string name;
  CrowdParams params;
  std::shared_ptr<ObstacleMap> map;
  std::vector<glm::dvec2> start, goal;
  // Scripted leaders: group g's leader walks leaders[g] (polyline) at leader_speed; empty:
  // every agent is its own group with its goal as a fixed leader.
  std::vector<std::vector<glm::dvec2>> leaders;
  std::vector<int> group_of;
  double leader_speed = 1.2;
  // Goals are lines x = goal.x (the attractor slides along with the agent's y): lanes free.
  bool line_goal = false;
  // Agents leave the scene when they reach their goal (the corridor's ends are exits: a goal
  // line 1 m before a closed end cannot hold a hundred people).
  bool leave_at_goal = false;
  double pref_speed = 1.0, dt = 0.25, goal_radius = 1.0;
  int max_steps = 1000;
};

struct Built {
  std::unique_ptr<CrowdCore> core;
  std::vector<std::size_t> leg;
  std::vector<glm::dvec2> leader_at;
};

Built build(const Setup& s) {
  Built b;
  b.core = std::make_unique<CrowdCore>(s.map, nullptr, s.params, 1);
  if (s.leaders.empty()) {
    for (std::size_t i = 0; i < s.start.size(); ++i) {
      const int g = b.core->add_group(s.goal[i]);
      b.core->add_agent(s.start[i], {0, 0}, g, s.pref_speed);
    }
  } else {
    for (const auto& path : s.leaders) {
      b.core->add_group(path.front());
      b.leg.push_back(0);
      b.leader_at.push_back(path.front());
    }
    for (std::size_t i = 0; i < s.start.size(); ++i)
      b.core->add_agent(s.start[i], {0, 0}, s.group_of[i], s.pref_speed);
  }
  return b;
}

double goal_distance(const Setup& s, std::size_t i, double x, double y) {
  if (s.line_goal) return std::abs(x - s.goal[i].x);
  return std::hypot(x - s.goal[i].x, y - s.goal[i].y);
}

void drive_leaders(const Setup& s, Built& b, double dt) {
  if (s.line_goal) {
    const auto& a = b.core->agents();
    for (std::size_t i = 0; i < a.size(); ++i) {
      GroupDrive d;
      d.leader = {s.goal[i].x, a.y[i]};
      b.core->set_drive(int(i), d);
    }
  }
  for (std::size_t g = 0; g < s.leaders.size(); ++g) {
    const auto& path = s.leaders[g];
    double left = s.leader_speed * dt;
    while (b.leg[g] + 1 < path.size() && left > 0) {
      const glm::dvec2 d = path[b.leg[g] + 1] - b.leader_at[g];
      const double len = std::hypot(d.x, d.y);
      if (len <= left) {
        b.leader_at[g] = path[++b.leg[g]];
        left -= len;
      } else {
        b.leader_at[g] += d * (left / len);
        left = 0;
      }
    }
    GroupDrive d;
    d.leader = b.leader_at[g];
    d.standing = b.leg[g] + 1 >= path.size();
    b.core->set_drive(int(g), d);
  }
}

bool all_reached(const Setup& s, const CrowdCore& c) {
  const auto& a = c.agents();
  for (std::size_t i = 0; i < a.size(); ++i)
    if (c.active(i) && goal_distance(s, i, a.x[i], a.y[i]) > s.goal_radius) return false;
  return true;
}

// Takes out the agents that reached their goal, where the scenario's goals are exits.
void leave(const Setup& s, CrowdCore& c) {
  if (!s.leave_at_goal) return;
  const auto& a = c.agents();
  for (std::size_t i = 0; i < a.size(); ++i)
    if (c.active(i) && goal_distance(s, i, a.x[i], a.y[i]) <= s.goal_radius) c.deactivate(i);
}

double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct Timed {
  double seconds = 0;      // wall time inside step()
  double cpu_seconds = 0;  // process CPU time inside step() (all threads)
  std::uint64_t agent_steps = 0, rays = 0, candidates = 0;
  double embree_seconds = 0;
  int steps = 0;
  std::string hash;
};

Timed timed_run(const Setup& s, int threads, bool profile) {
  Setup s2 = s;
  s2.params.profile_embree = profile;
  Built b = build(s2);
  Timed t;
  double stepping = 0, cpu = 0;
  for (t.steps = 0; t.steps < s.max_steps; ++t.steps) {
    if (t.steps % 20 == 0 && all_reached(s, *b.core)) break;
    drive_leaders(s2, b, s.dt);
    const double c0 = cpu_now();
    const auto t0 = std::chrono::steady_clock::now();
    b.core->step(s.dt, threads);
    stepping += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu += cpu_now() - c0;
    leave(s, *b.core);
  }
  t.seconds = stepping;
  t.cpu_seconds = cpu;
  t.agent_steps = b.core->total_stats().agent_steps;
  t.rays = b.core->total_stats().rays;
  t.candidates = b.core->total_stats().candidates;
  t.embree_seconds = b.core->total_stats().embree_seconds;
  t.hash = b.core->state_hash();
  return t;
}

struct Quality {
  double min_distance = std::numeric_limits<double>::infinity();
  double max_overlap = 0;              // share of a diameter
  std::uint64_t overlaps = 0;          // (pair, step) with distance < 2r
  std::uint64_t overlaps10 = 0;        // ... < 0.9 * 2r (more than 10% of a diameter)
  double mean_time = 0, max_time = 0;  // to goal, s
  int not_reached = 0;
  double path_ratio = 0;  // mean path length / straight distance
};

// Pairs of active agents closer than 2r, found through a sorted grid of cell 2r.
void pair_stats(const CrowdCore& c, Quality& q) {
  const auto& a = c.agents();
  const double r = c.params().radius, cell = 2 * r;
  std::vector<std::pair<std::int64_t, std::uint32_t>> keys;
  auto key = [&](double x, double y) {
    return (std::int64_t(std::floor(y / cell)) << 32) + std::int64_t(std::floor(x / cell) + 1e9);
  };
  for (std::size_t i = 0; i < a.size(); ++i)
    if (c.active(i)) keys.push_back({key(a.x[i], a.y[i]), std::uint32_t(i)});
  std::sort(keys.begin(), keys.end());
  for (std::size_t i = 0; i < a.size(); ++i)
    if (c.active(i))
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::int64_t k = key(a.x[i] + dx * cell, a.y[i] + dy * cell);
          auto it = std::lower_bound(keys.begin(), keys.end(), std::make_pair(k, std::uint32_t(0)));
          for (; it != keys.end() && it->first == k; ++it) {
            const std::uint32_t j = it->second;
            if (j <= i) continue;
            const double d = std::hypot(a.x[i] - a.x[j], a.y[i] - a.y[j]);
            q.min_distance = std::min(q.min_distance, d);
            if (d < 2 * r) {
              ++q.overlaps;
              if (d < 0.9 * 2 * r) ++q.overlaps10;
              q.max_overlap = std::max(q.max_overlap, (2 * r - d) / (2 * r));
            }
          }
        }
}

Quality quality_run(const Setup& s) {
  Built b = build(s);
  Quality q;
  const std::size_t n = s.start.size();
  std::vector<double> reached(n, -1), length(n, 0);
  int steps = 0;
  for (; steps < s.max_steps; ++steps) {
    drive_leaders(s, b, s.dt);
    const auto x0 = b.core->agents().x, y0 = b.core->agents().y;
    b.core->step(s.dt, 2);
    const auto& a = b.core->agents();
    bool all = true;
    for (std::size_t i = 0; i < n; ++i) {
      if (reached[i] >= 0) continue;
      length[i] += std::hypot(a.x[i] - x0[i], a.y[i] - y0[i]);
      if (goal_distance(s, i, a.x[i], a.y[i]) <= s.goal_radius)
        reached[i] = b.core->time();
      else
        all = false;
    }
    leave(s, *b.core);
    pair_stats(*b.core, q);
    if (all) break;
  }
  double sum_t = 0, sum_ratio = 0;
  int nr = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (reached[i] < 0) {
      ++q.not_reached;
      continue;
    }
    ++nr;
    sum_t += reached[i];
    q.max_time = std::max(q.max_time, reached[i]);
    const double straight = goal_distance(s, i, s.start[i].x, s.start[i].y) - s.goal_radius;
    sum_ratio += length[i] / std::max(straight, 1e-9);
  }
  q.mean_time = nr ? sum_t / nr : 0;
  q.path_ratio = nr ? sum_ratio / nr : 0;
  return q;
}

// RVO2's circle in its own units: radius 1.5, preferred speed 1, max speed 2, 10 neighbours
// within 15 m. N agents on ceil(N / 250) concentric rings (radius 200 + 5 k m, 250 per ring as
// in RVO2's example) walk to the antipodes.
Setup circle(int n) {
  Setup s;
  s.name = "circle N=" + std::to_string(n);
  s.params.radius = 1.5;
  s.params.max_speed = 2.0;
  s.params.neighbour_range = 15.0;
  s.params.max_neighbours = 10;
  s.params.flock_range = 0;
  s.params.max_mates = 0;
  // Collision strength scaled to these units: a body of 1.5 m at 1 m/s has a time scale
  // r / v 8x longer and an acceleration scale v^2 / r 10x smaller than a museum visitor
  // (0.25 m at 1.3 m/s), so avoidance must look further ahead (tau 2.5 s) and saturate
  // sooner (alpha(0) = 12 m/s^2, capped by max_accel 3 m/s^2); cf. RVO2's time horizon 10 s.
  s.params.collision_gain = 12.0;
  s.params.collision_tau = 2.5;
  s.map = std::make_shared<ObstacleMap>();
  s.map->finalize();
  const int rings = (n + 249) / 250;
  for (int i = 0; i < n; ++i) {
    const int ring = i % rings, k = i / rings, per = (n - ring + rings - 1) / rings;
    const double R = 200 + 5.0 * ring;
    const double ang = 2 * kPi * (k + 0.5 * ring / rings) / per;
    const glm::dvec2 p(R * std::cos(ang), R * std::sin(ang));
    s.start.push_back(p);
    s.goal.push_back(-p);
  }
  s.pref_speed = 1.0;
  s.dt = 0.25;
  s.goal_radius = 1.5;
  s.max_steps = 8000;
  return s;
}

void add_box(ObstacleMap& m, double x0, double y0, double x1, double y1, const std::string& name) {
  m.add_polygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, name);
}

// Museum units (radius 0.25, 1.3 m/s): a closed corridor 40 x 4 m, n agents each way, each
// attracted to the line 1 m before the far end (any lane).
Setup corridor(int n) {
  Setup s;
  s.name = "corridor counterflow N=" + std::to_string(2 * n);
  s.map = std::make_shared<ObstacleMap>();
  const double L = 40, W = 4, t = 0.2;
  add_box(*s.map, -t, -t, L + t, 0, "south");
  add_box(*s.map, -t, W, L + t, W + t, "north");
  add_box(*s.map, -t, 0, 0, W, "west");
  add_box(*s.map, L, 0, L + t, W, "east");
  s.map->finalize();
  for (int k = 0; k < n; ++k) {
    const double y = 0.5 + (k % 5) * 0.75, x = 0.6 + (k / 5) * 0.8;
    s.start.push_back({x, y});
    s.goal.push_back({L - 1.0, y});
    s.start.push_back({L - x, y});
    s.goal.push_back({1.0, y});
  }
  s.pref_speed = 1.3;
  s.dt = 0.04;
  s.goal_radius = 0.5;
  s.line_goal = true;
  s.leave_at_goal = true;
  s.max_steps = 4000;
  return s;
}

// Museum units: n agents in groups of 10 in a 10 x 10 m room leave through a 1 m door into a
// second room, following their (scripted) leaders through the door.
Setup bottleneck(int n) {
  Setup s;
  s.name = "bottleneck door 1.0 m N=" + std::to_string(n);
  s.map = std::make_shared<ObstacleMap>();
  const double t = 0.2, door = 1.0;
  add_box(*s.map, -t, -t, 20.2 + t, 0, "south");
  add_box(*s.map, -t, 10, 20.2 + t, 10 + t, "north");
  add_box(*s.map, -t, 0, 0, 10, "west");
  add_box(*s.map, 20.2, 0, 20.2 + t, 10, "east");
  add_box(*s.map, 10, 0, 10.2, 5 - door / 2, "jamb south");
  add_box(*s.map, 10, 5 + door / 2, 10.2, 10, "jamb north");
  s.map->finalize();
  const int groups = (n + 9) / 10;
  for (int g = 0; g < groups; ++g)
    s.leaders.push_back(
        {{5, 5}, {9.6, 5}, {10.6, 5}, {14.0 + (g % 3) * 2.0, 2.0 + (g / 3 % 4) * 2.0}});
  for (int k = 0; k < n; ++k) {
    s.start.push_back({0.6 + (k % 11) * 0.85, 0.6 + (k / 11) * 0.85});
    s.group_of.push_back(k / 10);
    const auto& end = s.leaders[std::size_t(k / 10)].back();
    s.goal.push_back(end);
  }
  s.pref_speed = 1.3;
  s.leader_speed = 1.0;
  s.dt = 0.04;
  s.goal_radius = 2.5;  // members stand around their leader's spot
  s.max_steps = 5000;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = std::getenv("SYNMOV_BENCH_QUICK") != nullptr;
  // Optional arguments: scenario names to run (a name is run when it contains an argument).
  // --speed: the 1- and 2-thread timings only (no Embree profile, no quality run).
  std::vector<std::string> only;
  bool speed_only = false;
  for (int k = 1; k < argc; ++k) {
    if (std::string(argv[k]) == "--speed")
      speed_only = true;
    else
      only.push_back(argv[k]);
  }
  std::vector<Setup> all;
  for (int n : quick ? std::vector<int>{250} : std::vector<int>{250, 1000, 5000})
    all.push_back(circle(n));
  all.push_back(corridor(quick ? 40 : 100));
  all.push_back(bottleneck(quick ? 40 : 100));
  std::vector<Setup> setups;
  for (auto& s : all)
    if (only.empty() || std::any_of(only.begin(), only.end(), [&](const std::string& o) {
          return s.name.find(o) != std::string::npos;
        }))
      setups.push_back(std::move(s));

  synmov::bench::print_header("crowd: co-field dynamics vs RVO2 (ORCA) figures");
  std::printf(
      "RVO2 reference (circle, radius 1.5, speed 1, 10 neighbours, dt 0.25): %.0f ns/agent-step "
      "1 thread (%.2f M/s), %.2f M/s 2 threads, overlaps up to %.2f of a diameter\n\n",
      kRvoNsPerAgentStep1, 1e3 / kRvoNsPerAgentStep1, kRvoAgentStepsPerS2 / 1e6, kRvoMaxOverlap);
  std::printf("%-30s %8s %8s %5s %8s %8s %6s %6s %6s %7s %8s %8s %8s %8s %6s %6s %s\n", "scenario",
              "Mstep/s1", "Mstep/s2", "x2", "ns/step1", "cpu ns1", "vsRVO", "cands", "rays",
              "embree", "min d/2r", "max ovl", "ovl>0", "ovl>10%", "t_mean", "t_max",
              "path ratio / 1-2 thr identical, state hash");
  for (const Setup& s : setups) {
    const Timed t1 = timed_run(s, 1, false);
    const Timed t2 = timed_run(s, 2, false);
    const Timed tp = speed_only ? Timed{} : timed_run(s, 1, true);
    const Quality q = speed_only ? Quality{} : quality_run(s);
    const double r1 = t1.agent_steps / t1.seconds, r2 = t2.agent_steps / t2.seconds;
    const double ns1 = 1e9 * t1.seconds / double(t1.agent_steps);
    const double cpu_ns1 = 1e9 * t1.cpu_seconds / double(t1.agent_steps);
    std::printf(
        "%-30s %8.3f %8.3f %5.2f %8.0f %8.0f %6.2f %6.1f %6.2f %6.1f%% %8.3f %8.3f %8llu %8llu "
        "%6.1f "
        "%6.1f %5.3f / %s",
        s.name.c_str(), r1 / 1e6, r2 / 1e6, r2 / r1, ns1, cpu_ns1, kRvoNsPerAgentStep1 / cpu_ns1,
        double(t1.candidates) / double(t1.agent_steps), double(t1.rays) / double(t1.agent_steps),
        100.0 * tp.embree_seconds / tp.seconds, q.min_distance / (2 * s.params.radius),
        q.max_overlap, (unsigned long long)q.overlaps, (unsigned long long)q.overlaps10,
        q.mean_time, q.max_time, q.path_ratio,
        t1.hash == t2.hash ? ("yes, " + t1.hash.substr(0, 12)).c_str() : "NO");
    if (q.not_reached) std::printf("  (%d not at goal after %d steps)", q.not_reached, s.max_steps);
    std::printf("\n");
    std::fflush(stdout);
  }
  std::printf(
      "\nns/step1: wall time per agent step on 1 thread; cpu ns1: process CPU time (robust on a "
      "loaded machine); vsRVO = RVO2's 800 ns / cpu ns1 (> 1 is faster); cands: people examined by "
      "the neighbour search per agent step. RVO2 figures are "
      "quoted, not run here. ovl counts are (pair, step) events; max ovl is the deepest overlap "
      "as a share of a diameter (RVO2: %.2f).\n",
      kRvoMaxOverlap);
  return 0;
}
