// synmov: synthetic movies for computer vision. `synmov <command> [options]`.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string_view>

#include "commands.h"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int, char**);
};

constexpr Command kCommands[] = {
    {"render", "render frames and ground truth of a scene (default: the built-in museum)",
     synmov::apps::run_render_command},
    {"score", "score a segmentation (CDnet rules) or a tracker (CLEAR MOT, IDF1, HOTA)",
     synmov::apps::run_score_command},
    {"dataset", "write CDnet, MOTChallenge and COCO datasets with their ground truth",
     synmov::apps::run_dataset_command},
    {"verify", "check a folder against its manifest.sha256", synmov::apps::run_verify_command},
    {"slurm", "write (or submit) the Slurm job array of a sharded dataset",
     synmov::apps::run_slurm_command},
#ifdef SYNMOV_HAVE_FIELDS
    {"fields", "write interest-field heat maps and leader tours", synmov::apps::run_fields_command},
#endif
#ifdef SYNMOV_HAVE_CHARACTERS
    {"strip", "write a strip of frames of one person through every animation class",
     synmov::apps::run_strip_command},
#endif
#ifdef SYNMOV_HAVE_SERVE
    {"serve", "run a scene as a server: camera, PTZ and character clients over gRPC",
     synmov::apps::run_serve_command},
    {"replay", "make a served session's frames again from its log",
     synmov::apps::run_replay_command},
#endif
#ifdef SYNMOV_HAVE_CROWD
    {"simulate", "simulate visitor groups and write trajectories",
     synmov::apps::run_simulate_command},
#endif
};

void usage(std::FILE* f) {
  std::fprintf(f, "usage: synmov <command> [options]   (synmov <command> --help)\n\ncommands:\n");
  for (const Command& c : kCommands) std::fprintf(f, "  %-10s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  // With no command, render the built-in museum with default options.
  if (argc < 2) {
    char render_name[] = "render";
    char* render_argv[] = {render_name, nullptr};
    return synmov::apps::run_render_command(1, render_argv);
  }
  const std::string_view cmd = argv[1];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    usage(stdout);
    return 0;
  }
  for (const Command& c : kCommands) {
    if (cmd == c.name) {
      try {
        return c.run(argc - 1, argv + 1);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "synmov %s: error: %s\n", c.name, e.what());
        return 1;
      }
    }
  }
  std::fprintf(stderr, "synmov: unknown command '%s'\n", argv[1]);
  usage(stderr);
  return 2;
}
