#include <sstream>

#include "synmov/base.h"

namespace synmov {

namespace {
std::string scene_error_text(const std::string& file, const std::string& path,
                             const std::string& reason) {
  std::string s = file.empty() ? "<scene>" : file;
  s += ": ";
  if (!path.empty()) s += path + ": ";
  s += reason;
  return s;
}
}  // namespace

SceneError::SceneError(std::string file, std::string json_path, std::string reason)
    : Error(scene_error_text(file, json_path, reason)),
      file_(std::move(file)),
      json_path_(std::move(json_path)),
      reason_(std::move(reason)) {}

void invariant_failed(const char* name, const char* expr, const char* file, int line) {
  std::ostringstream s;
  s << "synmov invariant '" << name << "' broken (" << expr << ") at " << file << ":" << line;
  throw InvariantError(s.str());
}

}  // namespace synmov
