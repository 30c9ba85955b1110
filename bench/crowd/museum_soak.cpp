// Soak run: the built-in museum for a long stretch of simulated time (default 24 hours) with
// visitors entering and leaving all day. The museum's four groups come back every `interval`
// seconds as new groups (same size, tastes, strategy, door and budget), so people keep entering
// through the doors and leaving when their budget is spent. Checks, independent of the crowd's
// own clip: every position and velocity finite; no step's path meets a wall stretch or pedestal
// of the floor-plan layout (PlanLayout::edge_walls grown by nothing, pedestal footprints), and
// the smallest clearance of a centre to them; resident memory (VmRSS) sampled every simulated
// hour must stay within the bound below. Exits 1 when a check fails.
//
//   museum_soak [--hours H] [--interval S] [--threads N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "synmov/base/geometry2d.h"
#include "synmov/crowd.h"
#include "synmov/lib.h"

namespace {

using namespace synmov;

/// Memory bound: resident memory after the first simulated hour may grow by at most
/// kRssSlackMiB plus kRssPerGroupKiB for every group the scene declares. What a person needs
/// (model, animator) is freed when the person leaves; what a group keeps (its leader trail
/// ring of 1024 points, 16 KiB, and its leader's state) stays until the simulation ends, so a
/// day of groups may grow the state by that much, and nothing may grow with time alone.
constexpr double kRssSlackMiB = 4.0;
constexpr double kRssPerGroupKiB = 32.0;

double rss_mib() {
  std::ifstream f("/proc/self/status");
  std::string key;
  while (f >> key) {
    if (key == "VmRSS:") {
      double kib = 0;
      f >> kib;
      return kib / 1024.0;
    }
    std::getline(f, key);
  }
  return -1;
}

struct Solid {
  std::vector<glm::dvec2> poly;  // convex, counter-clockwise
  std::string name;
};

std::vector<Solid> layout_solids(const Scene& scene) {
  const PlanLayout layout = plan_layout(scene);
  const double h = 0.5 * scene.plan.wall_thickness;
  std::vector<Solid> out;
  for (const EdgeWall& w : layout.edge_walls)
    out.push_back(
        {geo::box(w.a, w.u, w.s0 - (w.at_vertex0 ? h : 0), w.s1 + (w.at_vertex1 ? h : 0), -h, h),
         "wall of " + scene.plan.rooms[std::size_t(w.room)].id});
  for (const PedestalFootprint& p : layout.pedestals)
    out.push_back({p.corners, "pedestal " + scene.exhibits[std::size_t(p.exhibit)].id});
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  double hours = 24, interval = 600;
  int threads = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--hours")
      hours = std::atof(argv[i + 1]);
    else if (k == "--interval")
      interval = std::atof(argv[i + 1]);
    else if (k == "--threads")
      threads = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: museum_soak [--hours H] [--interval S] [--threads N]\n");
      return 2;
    }
  }
  if (!(hours > 0 && hours <= 240) || !(interval >= 60) || threads < 1) {
    std::fprintf(stderr, "museum_soak: hours in (0, 240], interval >= 60 s, threads >= 1\n");
    return 2;
  }

  Scene scene = builtin_museum();
  const std::vector<VisitorGroup> day = scene.groups;
  scene.groups.clear();
  const double duration = hours * 3600.0;
  for (int wave = 0; wave * interval < duration; ++wave)
    for (const VisitorGroup& g : day) {
      VisitorGroup v = g;
      v.id = g.id + "_" + std::to_string(wave);
      v.entry_time = g.entry_time + wave * interval;
      if (v.entry_time < duration) scene.groups.push_back(v);
    }
  int visitors = 0;
  for (const VisitorGroup& g : scene.groups) visitors += g.size;
  const StaticGeometry statics = build_static_geometry(scene);
  crowd::SimulationOptions opt;
  opt.threads = threads;
  crowd::CrowdSimulation sim(scene, &statics, opt);
  const std::vector<Solid> solids = layout_solids(scene);
  const double r = sim.core().params().radius;

  std::printf(
      "== museum soak: %.0f simulated hours, %zu groups (%d visitors) entering every %.0f s, "
      "%d thread(s)\n",
      hours, scene.groups.size(), visitors, interval, threads);
  const double dt = 1.0 / scene.fps;
  long non_finite = 0, crossings = 0, samples = 0;
  double min_clearance = 1e300;
  std::size_t max_present = 0;
  std::vector<crowd::AgentView> prev = sim.agents();
  double rss_first_hour = -1, rss_max = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const long per_hour = std::lround(3600.0 / dt);
  const long total = std::lround(duration / dt);
  for (long s = 1; s <= total; ++s) {
    sim.step(dt);
    // Every step: paths of this step against the layout's solids (people present in both).
    std::vector<crowd::AgentView> now = sim.agents();
    max_present = std::max(max_present, now.size());
    std::size_t j = 0;
    for (const crowd::AgentView& a : now) {
      if (!std::isfinite(a.position.x) || !std::isfinite(a.position.y) ||
          !std::isfinite(a.velocity.x) || !std::isfinite(a.velocity.y)) {
        ++non_finite;
        continue;
      }
      while (j < prev.size() && prev[j].id < a.id) ++j;
      const glm::dvec2 from =
          (j < prev.size() && prev[j].id == a.id) ? prev[j].position : a.position;
      for (const Solid& w : solids) {
        const double d = geo::segment_convex_distance(from, a.position, w.poly);
        min_clearance = std::min(min_clearance, d);
        if (!(d > 0)) {
          if (crossings < 5)
            std::printf("  crossing: person %u at t = %.2f s, %s\n", a.id, sim.time(),
                        w.name.c_str());
          ++crossings;
        }
      }
      ++samples;
    }
    prev = std::move(now);
    if (s % per_hour == 0 || s == total) {
      const double rss = rss_mib();
      if (rss_first_hour < 0) rss_first_hour = rss;
      rss_max = std::max(rss_max, rss);
      const double wall_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("  hour %5.1f: %3zu present, RSS %.1f MiB, %.0f s of wall time\n",
                  sim.time() / 3600.0, prev.size(), rss, wall_s);
      std::fflush(stdout);
    }
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double rss_bound =
      rss_first_hour + kRssSlackMiB + kRssPerGroupKiB / 1024.0 * double(scene.groups.size());
  const bool rss_ok = rss_max <= rss_bound;
  const bool ok = non_finite == 0 && crossings == 0 && rss_ok;
  std::printf("  %ld person-steps checked, most present at once %zu\n", samples, max_present);
  std::printf(
      "  non-finite %ld, wall/pedestal crossings %ld, min centre clearance %.4f m "
      "(radius %.2f m)\n",
      non_finite, crossings, min_clearance, r);
  std::printf("  RSS after hour 1 %.1f MiB, max %.1f MiB (bound %.1f MiB: %s)\n", rss_first_hour,
              rss_max, rss_bound, rss_ok ? "held" : "EXCEEDED");
  std::printf("  %.0f simulated s in %.0f s of wall time (%.0fx real time)\n", duration, wall_s,
              duration / wall_s);
  std::printf("%s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
