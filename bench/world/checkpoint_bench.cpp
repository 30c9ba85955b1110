// Exact checkpoints in the built-in museum (docs/checkpoints.md): what writing one and resuming
// from one cost against simulating from frame 0, at frames 250, 1500 and 4500 (10 s, 1 min and
// 3 min at 25 fps). No bake (texel 0): people do not depend on it. Per frame:
//  - setup: a fresh World's people_at(0): the crowd's derived state built from the scene
//    (obstacle map, rays, interest fields) and the placed people's models, no step;
//  - simulate: then people_at(frame): the steps from frame 0 (one run: it is the long one);
//  - bytes: the checkpoint's size;
//  - bytes ms: World::checkpoint() in memory (serialise and sha256), median likewise;
//  - save: World::save_checkpoint to a file (serialise, sha256, write, rename), median of
//    SYNMOV_BENCH_RUNS (5) runs after one warm-up;
//  - restore: World::restore_checkpoint of that file into a World made beforehand (read,
//    checksum, scene key, rebuild of the crowd's derived state from the scene: obstacle map,
//    rays, interest fields, character models; then the state), median likewise;
//  - resume +1: restore, then people_at(frame + 1) (one step and the pose of that frame);
//  - a check that the resumed World's frame + 1 equals the uninterrupted one's (exit 1 if not).
//
// Usage: checkpoint_bench [--threads T]   (T: crowd workers, default 1)
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "bench_harness.h"
#include "synmov/lib.h"
#include "synmov/world.h"

using namespace synmov;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string people_bytes(const FrameContent& c) {
  std::string s;
  for (const Mesh& m : c.dynamic)
    s.append(reinterpret_cast<const char*>(m.positions.data()),
             m.positions.size() * sizeof(glm::vec3));
  for (const PersonState& p : c.people) {
    s.append(reinterpret_cast<const char*>(&p.position), sizeof p.position);
    s.append(reinterpret_cast<const char*>(&p.velocity), sizeof p.velocity);
    s += p.anim;
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
      threads = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: checkpoint_bench [--threads T]\n");
      return 2;
    }
  }
  const int runs = bench::runs_from_env(5);
  const Scene museum = builtin_museum();
  WorldOptions wo;
  wo.threads = threads;
  wo.texel_size = 0;
  wo.bake_cache = "";
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("synmov_checkpoint_bench_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  bench::print_header("checkpoints of the built-in museum (no bake)");
  std::printf("%d crowd thread(s), %d timed runs; times in ms\n", threads, runs);
  std::printf("%6s %7s | %9s %11s | %9s %9s | %9s %9s | %9s %9s | %9s | %s\n", "frame", "people",
              "setup", "simulate", "bytes", "bytes ms", "save", "save max", "restore", "rest max",
              "resume +1", "same");
  bool all_same = true;
  for (int frame : {250, 1500, 4500}) {
    World world(museum, wo);
    const auto t00 = std::chrono::steady_clock::now();
    world.people_at(0);
    const double setup_ms = 1e3 * seconds_since(t00);
    const auto t0 = std::chrono::steady_clock::now();
    const FrameContent at = world.people_at(frame);
    const double simulate_ms = 1e3 * seconds_since(t0);
    const std::filesystem::path file = dir / ("frame_" + std::to_string(frame) + ".ckpt");
    const bench::Timing serialise = bench::time_runs([&] { (void)world.checkpoint(); }, runs);
    const bench::Timing save = bench::time_runs([&] { world.save_checkpoint(file); }, runs);
    const std::uintmax_t bytes = std::filesystem::file_size(file);
    World resumed(museum, wo);
    const bench::Timing restore = bench::time_runs([&] { resumed.restore_checkpoint(file); }, runs);
    const auto t1 = std::chrono::steady_clock::now();
    resumed.restore_checkpoint(file);
    const FrameContent next = resumed.people_at(frame + 1);
    const double resume_ms = 1e3 * seconds_since(t1);
    const bool same = people_bytes(next) == people_bytes(world.people_at(frame + 1));
    all_same = all_same && same;
    std::printf("%6d %7zu | %9.1f %11.1f | %9ju %9.2f | %9.2f %9.2f | %9.2f %9.2f | %9.2f | %s\n",
                frame, at.people.size(), setup_ms, simulate_ms, bytes, serialise.median_ms,
                save.median_ms, save.max_ms, restore.median_ms, restore.max_ms, resume_ms,
                same ? "yes" : "NO");
  }
  std::filesystem::remove_all(dir);
  if (!all_same) {
    std::printf("a resumed World's next frame DIFFERS from the uninterrupted one's\n");
    return 1;
  }
  return 0;
}
