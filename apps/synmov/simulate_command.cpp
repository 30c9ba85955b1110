// `synmov simulate`: the visitor groups of a scene through crowd/, written as trajectories.csv
// and a top-down paths.png.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cli_args.h"
#include "commands.h"
#include "output.h"
#include "synmov/crowd.h"
#include "synmov/lib.h"
#include "synmov/world.h"

namespace synmov::apps {

namespace fs = std::filesystem;

namespace {

constexpr const char* kUsage = R"(usage: synmov simulate [scene.json] [options]

Simulates the visitor groups of a scene (default: the built-in museum): groups enter through
their door at their entry time, follow their invisible leader to the exhibits they like, stand
and look, and leave when their time is spent. Writes
  <out>/trajectories.csv  one line per person present at t = 0 and after every step:
                          time,id,group,x,y,vx,vy,heading,anim,dominant,role
                          (seconds, person id >= 1 = the instance id in renders, group id,
                           metres, m/s, radians, animation class, dominant exhibit id or
                           empty, visitor or placed; the scene's placed people (group and
                           anim empty) walk their tracks on the plan)
  <out>/paths.png         top-down paths over the floor plan, one colour per person
  <out>/checkpoints/frame_NNNNNNNN.ckpt  with --checkpoint-every: exact checkpoints of the
                          scene's people at frame N (docs/checkpoints.md), from which `synmov
                          dataset` and World::restore_checkpoint continue bit for bit
Same scene and seed give bit-identical output on any number of threads.

options:
  --duration T   seconds to simulate, in [0, 1e6] (default 60)
  --dt S         time step in seconds, in [1e-4, 1] (default 0.04); at most 1e6 steps
                 (duration / dt) and 2e7 person-steps (trajectories.csv is built in
                 memory, about 100 bytes a line)
  --threads N    worker threads (default: hardware threads); output does not depend on it
  --out DIR      output folder (default ./out)
  --checkpoint-every S
                 also write a checkpoint every S seconds of scene time, in [1e-3, 1e6]: at
                 frames k * round(S * fps) (at least 1), k >= 1, up to the last frame within
                 --duration. Checkpoints are of the people as every frame shows them (a World
                 stepped at 1 / fps, animated), whatever --dt is; this doubles the work
  --quiet        no progress and no summary line
Ctrl-C (SIGINT) or SIGTERM stops at the next step and writes no trajectories.csv or paths.png
(exit status 128 + signal); checkpoints written by then stay (each file is complete).
)";

struct SimArgs {
  std::string scene_path;
  double duration = 60, dt = 0.04;
  int threads = 0;
  fs::path out = "out";
  double checkpoint_every = 0;  ///< seconds; 0 = no checkpoints
  bool quiet = false;
};

// Lines of trajectories.csv a run may build in memory: about 2 GB at 100 bytes a line.
constexpr double kMaxPersonSteps = 2e7;

SimArgs parse_args(int argc, char** argv) {
  SimArgs a;
  ArgReader r(argc, argv);
  while (!r.done()) {
    bool opt = false;
    const std::string tok = r.next(opt);
    if (common_token(tok, opt, &a.scene_path)) {
      continue;
    } else if (tok == "--duration") {
      a.duration = parse_double(tok, r.value(tok), 0, kMaxSceneSeconds);
    } else if (tok == "--dt") {
      // Longer steps walk people through walls (the scene's fps has the same bound).
      a.dt = parse_double(tok, r.value(tok), 1e-4, 1);
    } else if (tok == "--threads") {
      a.threads = int(parse_int(tok, r.value(tok), 1, 1024));
    } else if (tok == "--out") {
      a.out = r.value(tok);
      if (a.out.empty()) throw UsageError("--out: empty path");
    } else if (tok == "--checkpoint-every") {
      a.checkpoint_every = parse_double(tok, r.value(tok), 1e-3, kMaxSceneSeconds);
    } else if (tok == "--quiet") {
      r.no_value(tok);
      a.quiet = true;
    } else {
      throw UsageError("unknown option '" + tok + "'");
    }
  }
  step_count(a.duration, a.dt);
  return a;
}

void append_double(std::string& s, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  s += buf;
}

}  // namespace

void parse_simulate_options(int argc, char** argv) {
  (void)parse_args(argc, argv);
}

int run_simulate_command(int argc, char** argv) {
  SimArgs args;
  if (const int rc = parse_command_line("simulate", kUsage, parse_args, argc, argv, args); rc >= 0)
    return rc;
  // From here a Ctrl-C is recorded and honoured at the next boundary (a second one ends the
  // process at once): during the set-up below, that is before the first file is written.
  install_interrupt_handlers();
  const Scene scene = args.scene_path.empty() ? builtin_museum() : load_scene(args.scene_path);
  const StaticGeometry statics = build_static_geometry(scene);
  crowd::SimulationOptions opt;
  opt.threads =
      args.threads > 0 ? args.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  opt.animate = false;
  crowd::CrowdSimulation sim(scene, &statics, opt);

  const long steps = step_count(args.duration, args.dt);
  // trajectories.csv is built in memory, a line per person per step (about 100 bytes), and the
  // closest-pair figure costs people^2 a step: bound the product before the work.
  long people = 0;
  for (const VisitorGroup& g : scene.groups) people += g.size;
  people += long(scene.people.size());
  if (double(people) * double(steps + 1) > kMaxPersonSteps) {
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "--duration / --dt: %ld steps for %ld visitors is %.3g person-steps (about %.3g "
                  "GB of CSV in memory); the limit is %.3g",
                  steps, people, double(people) * double(steps),
                  double(people) * double(steps) * 100e-9, kMaxPersonSteps);
    throw Error(msg);
  }
  // Checked before the simulation: it writes nothing when stopped, and refuses a bad --out
  // before minutes of work.
  const OutputFolder out(args.out);
  // Checkpoints come from a World at the scene's fps (the frames `synmov render` and `synmov
  // dataset` show), stepped alongside the simulation; no bake: people do not depend on it.
  std::unique_ptr<World> world;
  long ckpt_every = 0, ckpt_next = 0, ckpt_last = -1, ckpt_written = 0;
  fs::path ckpt_dir;
  if (args.checkpoint_every > 0) {
    WorldOptions wo;
    wo.threads = opt.threads;
    wo.texel_size = 0;
    wo.bake_cache = "";
    world = std::make_unique<World>(scene, wo);
    ckpt_every = std::max(1L, std::lround(args.checkpoint_every * scene.fps));
    ckpt_next = ckpt_every;
    ckpt_last = long(std::floor(args.duration * scene.fps + 1e-9));
  }
  // Writes the checkpoints of every frame up to scene time t.
  const auto checkpoints_until = [&](double t) {
    while (world && ckpt_next <= ckpt_last && double(ckpt_next) <= t * scene.fps + 1e-9) {
      world->people_at(int(ckpt_next));
      if (ckpt_written == 0) {  // made at the first checkpoint: a stopped run writes nothing
        ckpt_dir = out.folder("checkpoints");
        out.remove_stale_temporaries(ckpt_dir);
      }
      world->save_checkpoint(
          out.path(fs::path("checkpoints") / checkpoint_file_name(int(ckpt_next))));
      ++ckpt_written;
      ckpt_next += ckpt_every;
    }
  };
  Progress progress(!args.quiet);
  std::string csv = "time,id,group,x,y,vx,vy,heading,anim,dominant,role\n";
  std::vector<std::vector<glm::dvec2>> paths;
  std::vector<std::uint32_t> ids;
  double min_distance = std::numeric_limits<double>::infinity();
  const auto add_path = [&](std::uint32_t id, glm::dvec2 p) {
    if (paths.size() < id) paths.resize(id), ids.resize(id);
    paths[id - 1].push_back(p);
    ids[id - 1] = id;
  };
  // The scene's placed people at time t: where world/ puts them (their tracks on the plan).
  std::vector<PersonTrack> tracks;
  if (!scene.people.empty()) tracks = person_tracks(scene, PlanRouter(scene, kPlacedPersonRadius));
  const auto placed_rows = [&](double t) {
    for (std::size_t i = 0; i < scene.people.size(); ++i) {
      const TrackPose pose = track_pose(tracks[i], t);
      const glm::dvec2 at = pose.position;
      append_double(csv, t);
      csv += ',' + std::to_string(scene.placed_person_id(i)) + ",,";
      for (double x : {at.x, at.y, pose.velocity.x, pose.velocity.y, pose.heading}) {
        append_double(csv, x);
        csv += ',';
      }
      csv += ",,placed\n";
      add_path(scene.placed_person_id(i), at);
    }
  };
  // Everyone present at time t (after the step that reached it): visitors, then placed people.
  const auto rows = [&](double t) {
    const auto people = sim.agents();
    for (const auto& v : people) {
      append_double(csv, t);
      csv += ',' + std::to_string(v.id) + ',' + scene.groups[std::size_t(v.group)].id + ',';
      for (double x : {v.position.x, v.position.y, v.velocity.x, v.velocity.y, v.heading}) {
        append_double(csv, x);
        csv += ',';
      }
      csv += v.anim_name + ',';
      if (v.dominant_exhibit >= 0) csv += scene.exhibits[std::size_t(v.dominant_exhibit)].id;
      csv += ",visitor\n";
      add_path(v.id, v.position);
    }
    placed_rows(t);
    return people;
  };
  // t = 0, before the first step: the placed people where they start (groups enter during
  // the steps, a group with entry time 0 in the first one).
  rows(0.0);
  for (long k = 0; k < steps; ++k) {
    if (interrupted()) {
      progress.finish();
      std::fprintf(stderr,
                   "synmov simulate: interrupted by signal %d at %.9g of %.9g simulated s; "
                   "%s\n",
                   interrupted(), sim.time(), args.duration,
                   ckpt_written == 0 ? "nothing written"
                                     : ("no trajectories written; the " +
                                        std::to_string(ckpt_written) + " checkpoints written stay")
                                           .c_str());
      return kExitInterruptedBase + interrupted();
    }
    sim.step(args.dt);
    progress.update("synmov simulate", sim.time(), double(steps) * args.dt, "simulated s");
    const auto people = rows(sim.time());
    checkpoints_until(sim.time());
    for (std::size_t i = 0; i < people.size(); ++i)
      for (std::size_t j = i + 1; j < people.size(); ++j) {
        const glm::dvec2 d = people[i].position - people[j].position;
        min_distance = std::min(min_distance, std::sqrt(d.x * d.x + d.y * d.y));
      }
  }
  checkpoints_until(args.duration);  // frames after the last step's time, within --duration
  progress.finish();
  write_file_atomic(out.path("trajectories.csv"), csv);
  write_png(out.path("paths.png"),
            crowd::draw_paths(scene, sim.core().obstacles(), paths, ids, 40.0));
  if (!args.quiet) {
    const auto st = sim.core().total_stats();
    std::printf(
        "simulated %ld steps of %.3g s: %zu people, %llu agent-steps, %.2f rays per agent-step, "
        "%llu wall contacts, min distance between people %.3f m -> %s\n",
        steps, args.dt, paths.size(), (unsigned long long)st.agent_steps,
        st.agent_steps ? double(st.rays) / double(st.agent_steps) : 0.0,
        (unsigned long long)st.contacts, min_distance, args.out.string().c_str());
    if (world) std::printf("wrote %ld checkpoints every %ld frames\n", ckpt_written, ckpt_every);
  }
  return 0;
}

}  // namespace synmov::apps
