// libFuzzer harness for the command-line option parsers of every `synmov` subcommand: any
// argument list must either parse or throw UsageError with a message. Anything else (another
// exception, a crash, a sanitizer report, a hang) is a bug and escapes to libFuzzer.
//
// Input: the first byte picks the subcommand (modulo the number built); the rest is split at
// NUL bytes into the arguments after the command name (at most kMaxArgs of them).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cli_args.h"
#include "commands.h"

namespace {

constexpr std::size_t kMaxArgs = 64;

using Parser = void (*)(int, char**);

struct Subcommand {
  const char* name;
  Parser parse;
};

const Subcommand kSubcommands[] = {
    {"render", synmov::apps::parse_render_options},
    {"dataset", synmov::apps::parse_dataset_options},
    {"verify", synmov::apps::parse_verify_options},
    {"slurm", synmov::apps::parse_slurm_options},
    {"segmentation", synmov::apps::parse_score_segmentation_options},
    {"tracking", synmov::apps::parse_score_tracking_options},
#ifdef SYNMOV_HAVE_FIELDS
    {"fields", synmov::apps::parse_fields_options},
#endif
#ifdef SYNMOV_HAVE_CHARACTERS
    {"strip", synmov::apps::parse_strip_options},
#endif
#ifdef SYNMOV_HAVE_CROWD
    {"simulate", synmov::apps::parse_simulate_options},
#endif
#ifdef SYNMOV_HAVE_SERVE
    {"serve", synmov::apps::parse_serve_options},
    {"replay", synmov::apps::parse_replay_options},
#endif
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const Subcommand& cmd = kSubcommands[data[0] % (sizeof kSubcommands / sizeof kSubcommands[0])];
  std::vector<std::string> args{cmd.name};
  std::string cur;
  for (std::size_t i = 1; i < size && args.size() <= kMaxArgs; ++i) {
    if (data[i] == 0) {
      args.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(char(data[i]));
    }
  }
  if (size > 1 && args.size() <= kMaxArgs) args.push_back(cur);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  try {
    cmd.parse(int(args.size()), argv.data());
  } catch (const synmov::apps::UsageError& e) {
    // Refused: fine, as long as it says why.
    if (std::string(e.what()).empty()) __builtin_trap();
  }
  return 0;
}
