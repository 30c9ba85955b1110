// Small, strict argument parsing shared by the subcommands: every malformed value is an error
// that names the option.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace synmov::apps {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Thrown by a parser when --help or -h is given.
class HelpRequested : public UsageError {
 public:
  HelpRequested() : UsageError("help requested") {}
};

/// Walks argv; options take their value as the next argument or after '='.
class ArgReader {
 public:
  ArgReader(int argc, char** argv) : args_(argv + 1, argv + argc) {}
  bool done() const { return i_ >= args_.size(); }
  /// The next token; sets `option` true when it starts with "--".
  std::string next(bool& option) {
    std::string a = args_[i_++];
    option = a.size() > 2 && a.rfind("--", 0) == 0;
    if (option) {
      const auto eq = a.find('=');
      if (eq != std::string::npos) {
        pending_ = a.substr(eq + 1);
        has_pending_ = true;
        a = a.substr(0, eq);
      }
    }
    return a;
  }
  std::string value(std::string_view option) {
    if (has_pending_) {
      has_pending_ = false;
      return pending_;
    }
    if (done()) throw UsageError(std::string(option) + " needs a value");
    return args_[i_++];
  }
  void no_value(std::string_view option) {
    if (has_pending_) throw UsageError(std::string(option) + " takes no value");
  }

 private:
  std::vector<std::string> args_;
  std::size_t i_ = 0;
  std::string pending_;
  bool has_pending_ = false;
};

/// Tokens every command shares: -h / --help, and the one positional scene file (when
/// `scene_path` is given). Returns true when `tok` was one of them.
inline bool common_token(const std::string& tok, bool option, std::string* scene_path) {
  if (tok == "-h" || tok == "--help") throw HelpRequested();
  if (option || !scene_path) return false;
  if (!scene_path->empty())
    throw UsageError("more than one scene file given ('" + *scene_path + "', '" + tok + "')");
  *scene_path = tok;
  return true;
}

/// Runs `parse(argc, argv)` into `out`. On --help prints `usage` to stdout and returns 0; on a
/// usage error prints it and `usage` to stderr and returns 2; returns -1 when parsing succeeded.
template <class Args, class Parse>
int parse_command_line(const char* command, const char* usage, Parse&& parse, int argc, char** argv,
                       Args& out) {
  try {
    out = parse(argc, argv);
  } catch (const HelpRequested&) {
    std::fputs(usage, stdout);
    return 0;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "synmov %s: %s\n%s", command, e.what(), usage);
    return 2;
  }
  return -1;
}

inline long parse_int(std::string_view option, const std::string& text, long lo, long hi) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno != 0 || v < lo || v > hi)
    throw UsageError(std::string(option) + ": '" + text + "' is not an integer in [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

inline double parse_double(std::string_view option, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno != 0 || !(v >= lo && v <= hi)) {
    char range[64];
    std::snprintf(range, sizeof range, "[%g, %g]", lo, hi);
    throw UsageError(std::string(option) + ": '" + text + "' is not a number in " + range);
  }
  return v;
}

/// Steps a run of `duration` seconds at `dt` may take: more is hours of work for a number
/// nobody meant (and simulate holds its CSV in memory, about 100 bytes per person per step).
inline constexpr long kMaxSteps = 1000000;

/// round(duration / dt), refused past kMaxSteps with both options named.
inline long step_count(double duration, double dt) {
  const double steps = duration / dt;
  if (!(steps <= double(kMaxSteps)))
    throw UsageError("--duration / --dt: " + std::to_string(std::llround(steps)) +
                     " steps; the limit is " + std::to_string(kMaxSteps) +
                     " (raise --dt or shorten --duration)");
  return std::lround(steps);
}

inline std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    if (end > start) out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

}  // namespace synmov::apps
