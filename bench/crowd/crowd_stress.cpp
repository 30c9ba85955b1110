// Long stability stress run of the co-field crowd: 1 to 5000 agents, time steps from 1 ms to
// 0.5 s, people spawned on top of each other, a leader out of sight for minutes, a narrow door,
// a dead-end room. Every step is checked by independent code (tests/crowd/crowd_test_util.h):
// no NaN or Inf, zero wall crossings and no centre closer than r to a wall along the step's
// segment, speeds and field accelerations within their caps, people's overlap within the
// stated bounds. Prints one line per run with timing and the worst figures; exits 1 on any
// violation. SYNMOV_BENCH_QUICK=1 shortens every run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_harness.h"
#include "crowd_test_util.h"

using namespace synmov::crowd;
using crowd_test::Box;

namespace {

// Stated bounds (docs/crowd.md), share of a diameter.
constexpr double kFlowOverlapBound = 0.20;
constexpr double kCrushOverlapBound = 0.40;
// Thousands of people converging on one spot (5000 pulled to the hall's centre).
constexpr double kMassCrushOverlapBound = 0.60;

struct Worst {
  long non_finite = 0, crossings = 0, too_close = 0, speed_over = 0, accel_over = 0;
  double max_overlap = 0, min_clearance = 1e300;
};

// Deepest overlap among all pairs, through a sorted grid of cell 2r.
double max_overlap(const CrowdCore& c) {
  const auto& a = c.agents();
  const double r = c.params().radius, cell = 2 * r;
  std::vector<std::pair<long long, std::uint32_t>> keys;
  auto key = [&](double x, double y) {
    return (static_cast<long long>(std::floor(y / cell)) << 32) +
           static_cast<long long>(std::floor(x / cell) + 1e9);
  };
  for (std::size_t i = 0; i < a.size(); ++i)
    if (c.active(i)) keys.push_back({key(a.x[i], a.y[i]), std::uint32_t(i)});
  std::sort(keys.begin(), keys.end());
  double worst = 0;
  for (const auto& [k0, i] : keys)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const long long k = key(a.x[i] + dx * cell, a.y[i] + dy * cell);
        auto it = std::lower_bound(keys.begin(), keys.end(), std::make_pair(k, std::uint32_t(0)));
        for (; it != keys.end() && it->first == k; ++it)
          if (it->second > i)
            worst = std::max(
                worst,
                (2 * r - std::hypot(a.x[i] - a.x[it->second], a.y[i] - a.y[it->second])) / (2 * r));
      }
  return worst;
}

struct Run {
  std::string name;
  std::vector<Box> boxes;
  std::vector<crowd_test::LeaderPath> leaders;
  std::vector<glm::dvec2> starts;
  std::vector<int> groups;
  double dt = 0.04, seconds = 60, pref = 1.3, bound = kFlowOverlapBound;
  double settle = 0;  // s: overlap is measured from then on (people spawned on top of each other)
};

bool execute(const Run& run) {
  auto map = crowd_test::make_map(run.boxes);
  CrowdCore core(map, nullptr, CrowdParams{}, 17);
  std::vector<crowd_test::LeaderPath> leaders = run.leaders;
  for (const auto& l : leaders) core.add_group(l.at);
  for (std::size_t i = 0; i < run.starts.size(); ++i)
    core.add_agent(run.starts[i], {0, 0}, run.groups[i], run.pref);
  crowd_test::CrossingChecker walls{run.boxes, core.params().radius};
  crowd_test::StepChecker inv;
  Worst w;
  const int steps = int(std::lround(run.seconds / run.dt));
  double stepping = 0;
  const bool big = run.starts.size() > 1000;
  for (int s = 0; s < steps; ++s) {
    for (std::size_t g = 0; g < leaders.size(); ++g) {
      leaders[g].advance(run.dt);
      leaders[g].drive(core, int(g));
    }
    const auto x0 = core.agents().x, y0 = core.agents().y;
    const auto vx0 = core.agents().vx, vy0 = core.agents().vy;
    const auto t0 = std::chrono::steady_clock::now();
    core.step(run.dt, 2);
    stepping += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto& a = core.agents();
    for (std::size_t i = 0; i < a.size(); ++i) walls.check(x0[i], y0[i], a.x[i], a.y[i]);
    // The pairwise part of StepChecker is O(N^2): use it only for small crowds.
    if (!big) {
      inv.check(core, vx0, vy0, run.dt);
    } else {
      crowd_test::StepChecker caps;
      std::vector<double> none;
      for (std::size_t i = 0; i < a.size(); ++i) {
        if (!std::isfinite(a.x[i]) || !std::isfinite(a.y[i]) || !std::isfinite(a.vx[i]) ||
            !std::isfinite(a.vy[i]))
          ++w.non_finite;
        if (std::hypot(a.vx[i], a.vy[i]) > core.params().max_speed * (1 + 1e-12)) ++w.speed_over;
        if (std::hypot(a.ax[i], a.ay[i]) > core.params().max_accel * (1 + 1e-12)) ++w.accel_over;
      }
    }
    if (core.time() >= run.settle) w.max_overlap = std::max(w.max_overlap, max_overlap(core));
  }
  w.non_finite += inv.non_finite;
  w.speed_over += inv.speed_over;
  w.accel_over += inv.accel_over;
  w.crossings = walls.crossings;
  w.too_close = walls.too_close;
  w.min_clearance = walls.min_clearance;
  const bool ok = w.non_finite == 0 && w.crossings == 0 && w.too_close == 0 && w.speed_over == 0 &&
                  w.accel_over == 0 && w.max_overlap < run.bound;
  const auto st = core.total_stats();
  std::printf(
      "%-34s %5zu agents dt %-6g %6d steps %8.2f s  %6.3f us/agent-step  rays %5.2f  "
      "NaN %ld  cross %ld  near %ld  v>cap %ld  a>cap %ld  min wall clr %.4f m  max "
      "overlap %.3f (bound %.2f)  %s\n",
      run.name.c_str(), run.starts.size(), run.dt, steps, stepping,
      1e6 * stepping / double(st.agent_steps), double(st.rays) / double(st.agent_steps),
      w.non_finite, w.crossings, w.too_close, w.speed_over, w.accel_over, w.min_clearance,
      w.max_overlap, run.bound, ok ? "ok" : "FAIL");
  std::fflush(stdout);
  return ok;
}

std::vector<Box> hall_with_pillars(double size) {
  std::vector<Box> b = crowd_test::corridor(size, size);
  for (double x = 10; x < size - 5; x += 15)
    for (double y = 10; y < size - 5; y += 15) b.push_back({x, y, x + 1.2, y + 1.2});
  return b;
}

}  // namespace

int main() {
  const bool quick = std::getenv("SYNMOV_BENCH_QUICK") != nullptr;
  const double scale = quick ? 0.25 : 1.0;
  std::vector<Run> runs;

  // 1 to 5000 agents in a pillared hall, 10 groups following leaders around.
  for (int n : {1, 100, 1000, 5000}) {
    for (double dt : {0.04, 0.25, 0.5}) {
      if (n == 5000 && dt == 0.04 && quick) continue;
      Run r;
      r.name = "hall with pillars";
      const double size = n >= 1000 ? 120 : 40;
      r.boxes = hall_with_pillars(size);
      for (int g = 0; g < 10; ++g) {
        const double a = 0.6 * g;
        r.leaders.emplace_back(
            std::vector<glm::dvec2>{
                {size / 2, size / 2},
                {size / 2 + size / 3 * std::cos(a), size / 2 + size / 3 * std::sin(a)},
                {size / 2 - size / 3 * std::sin(a), size / 2 + size / 3 * std::cos(a)},
                {size / 2 - size / 3 * std::cos(a), size / 2 - size / 3 * std::sin(a)}},
            1.2);
      }
      const int side = int(std::ceil(std::sqrt(double(n))));
      for (int k = 0; k < n; ++k) {
        r.starts.push_back(
            {2.0 + (k % side) * (size - 4) / side, 2.0 + (k / side) * (size - 4) / side});
        r.groups.push_back(k % 10);
      }
      // Agents on a pillar: nudge them off (the spawn check would refuse them), further while
      // the spot is taken (two nudged onto one spot would start as a 100% overlap).
      for (std::size_t k = 0; k < r.starts.size(); ++k) {
        auto& p = r.starts[k];
        bool nudged = false;
        for (const Box& b : r.boxes)
          if (crowd_test::box_distance(b, p.x, p.y) < 0.3) p.x = b.x1 + 0.35, nudged = true;
        if (!nudged) continue;
        auto taken = [&] {
          for (std::size_t j = 0; j < r.starts.size(); ++j)
            if (j != k && std::hypot(r.starts[j].x - p.x, r.starts[j].y - p.y) < 0.55) return true;
          return false;
        };
        while (taken()) p.x += 0.6;
      }
      r.dt = dt;
      r.seconds = (n >= 5000 ? 30 : 90) * scale;
      // Everybody starts pulled towards the hall's centre, where the ten leaders start: a
      // converging crush for the large crowds.
      r.bound =
          n >= 5000 ? kMassCrushOverlapBound : (n >= 1000 ? kCrushOverlapBound : kFlowOverlapBound);
      runs.push_back(r);
    }
  }
  // 1 ms steps.
  {
    Run r;
    r.name = "counterflow corridor, 1 ms steps";
    r.boxes = crowd_test::corridor(20, 3);
    r.leaders.emplace_back(std::vector<glm::dvec2>{{19.5, 1.5}});
    r.leaders.emplace_back(std::vector<glm::dvec2>{{0.5, 1.5}});
    for (int k = 0; k < 24; ++k) {
      const double y = 0.4 + (k % 4) * 0.73, x = 1.0 + (k / 4) * 0.7;
      r.starts.push_back({x, y});
      r.groups.push_back(0);
      r.starts.push_back({19 - x, y});
      r.groups.push_back(1);
    }
    r.dt = 0.001;
    r.seconds = 20 * scale;
    runs.push_back(r);
  }
  // 300 people spawned on one point.
  for (double dt : {0.04, 0.5}) {
    Run r;
    r.name = "300 spawned on one point";
    r.boxes = crowd_test::corridor(30, 30);
    r.leaders.emplace_back(std::vector<glm::dvec2>{{15, 15}});
    r.starts.assign(300, {15, 15});
    r.groups.assign(300, 0);
    r.dt = dt;
    r.seconds = 60 * scale;
    r.settle = 10;
    r.bound = kCrushOverlapBound;
    runs.push_back(r);
  }
  // Leader out of sight for minutes: it leaves room A through the door and circles in room B.
  {
    Run r;
    r.name = "leader out of sight for 5 minutes";
    r.boxes = crowd_test::two_rooms(1.0);
    std::vector<glm::dvec2> path = {{5, 2}, {9, 5}, {11.5, 5}};
    for (int k = 0; k < 40; ++k) path.push_back(k % 2 ? glm::dvec2(19, 1) : glm::dvec2(19, 9));
    r.leaders.emplace_back(path, 0.5);
    for (int k = 0; k < 30; ++k) {
      r.starts.push_back({1 + (k % 6) * 0.8, 1 + (k / 6) * 0.8});
      r.groups.push_back(0);
    }
    r.seconds = 300 * scale;
    runs.push_back(r);
  }
  // Narrow door (0.6 m for a 0.5 m body) and a dead end.
  for (double dt : {0.04, 0.25}) {
    Run r;
    r.name = "narrow door 0.6 m";
    r.boxes = crowd_test::two_rooms(0.6);
    r.leaders.emplace_back(std::vector<glm::dvec2>{{5, 5}, {9.5, 5}, {11, 5}, {15, 5}}, 1.0);
    for (int k = 0; k < 60; ++k) {
      r.starts.push_back({0.6 + (k % 10) * 0.9, 0.6 + (k / 10) * 0.9});
      r.groups.push_back(0);
    }
    r.dt = dt;
    r.seconds = 120 * scale;
    runs.push_back(r);
  }
  for (double dt : {0.04, 0.5}) {
    Run r;
    r.name = "dead-end room crush";
    r.boxes = {{-0.2, -0.2, 12.2, 0}, {-0.2, 2, 8, 2.2},  {-0.2, 0, 0, 2},
               {8, 2, 8.2, 4.2},      {12, 0, 12.2, 4.2}, {8, 4, 12.2, 4.2}};
    r.leaders.emplace_back(std::vector<glm::dvec2>{{11.5, 3.5}});
    for (int k = 0; k < 60; ++k) {
      r.starts.push_back({0.5 + (k / 3) * 0.38, 0.4 + (k % 3) * 0.6});
      r.groups.push_back(0);
    }
    r.dt = dt;
    r.seconds = 120 * scale;
    r.bound = kCrushOverlapBound;
    runs.push_back(r);
  }

  synmov::bench::print_header("crowd stress: independent checks every step");
  bool ok = true;
  for (const Run& r : runs) ok = execute(r) && ok;
  std::printf("%s\n", ok ? "all stress runs within bounds" : "STRESS FAILURES");
  return ok ? 0 : 1;
}
