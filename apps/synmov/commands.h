// Subcommands of the synmov command-line program. Each takes argv with argv[0] = its name and
// returns the process exit code; errors are printed to stderr.
#pragma once

#include <string>

namespace synmov::apps {

int run_render_command(int argc, char** argv);
/// `synmov score segmentation|tracking ...`: dispatches to the two below.
int run_score_command(int argc, char** argv);
int run_score_segmentation_command(int argc, char** argv);
int run_score_tracking_command(int argc, char** argv);
int run_verify_command(int argc, char** argv);
int run_dataset_command(int argc, char** argv);
/// `synmov slurm SPEC`: sbatch scripts of a sharded dataset (docs/scale-out.md).
int run_slurm_command(int argc, char** argv);
#ifdef SYNMOV_HAVE_FIELDS
int run_fields_command(int argc, char** argv);
#endif
#ifdef SYNMOV_HAVE_CHARACTERS
int run_strip_command(int argc, char** argv);
#endif
#ifdef SYNMOV_HAVE_CROWD
int run_simulate_command(int argc, char** argv);
#endif
#ifdef SYNMOV_HAVE_SERVE
/// `synmov serve`, `synmov replay` (serve/, docs/serve.md).
int run_serve_command(int argc, char** argv);
int run_replay_command(int argc, char** argv);
#endif

// The option parsers alone (fuzz/options_fuzz.cpp): each parses argv exactly as its command
// does and does nothing else. A bad command line throws UsageError (cli_args.h; HelpRequested
// for --help); nothing else may escape.
void parse_render_options(int argc, char** argv);
void parse_score_segmentation_options(int argc, char** argv);
void parse_score_tracking_options(int argc, char** argv);
void parse_verify_options(int argc, char** argv);
void parse_dataset_options(int argc, char** argv);
/// What a plan (synmov slurm) needs of a `synmov dataset` command line, parsed as
/// parse_dataset_options does (UsageError alike): the scene file ("" = the built-in museum) and
/// the frames [first, last).
struct DatasetRange {
  std::string scene_path;
  int first = 0, last = 0;
};
DatasetRange parse_dataset_range(int argc, char** argv);
void parse_slurm_options(int argc, char** argv);
#ifdef SYNMOV_HAVE_FIELDS
void parse_fields_options(int argc, char** argv);
#endif
#ifdef SYNMOV_HAVE_CHARACTERS
void parse_strip_options(int argc, char** argv);
#endif
#ifdef SYNMOV_HAVE_CROWD
void parse_simulate_options(int argc, char** argv);
#endif
#ifdef SYNMOV_HAVE_SERVE
void parse_serve_options(int argc, char** argv);
void parse_replay_options(int argc, char** argv);
#endif

}  // namespace synmov::apps
