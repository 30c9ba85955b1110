// synmov base: the error types of the public API and named invariant checks.
#pragma once

#include <stdexcept>
#include <string>

namespace synmov {

/// Base of every error synmov throws at its public API. what() is a complete sentence.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad scene or model input. what() = "<file>: <json path>: <reason>".
class SceneError : public Error {
 public:
  SceneError(std::string file, std::string json_path, std::string reason);
  const std::string& file() const { return file_; }
  /// JSON pointer style path, e.g. "/cameras/2/fx"; empty for whole-file errors.
  const std::string& json_path() const { return json_path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_, json_path_, reason_;
};

/// A broken internal invariant (a bug in synmov, not bad input).
class InvariantError : public Error {
 public:
  using Error::Error;
};

[[noreturn]] void invariant_failed(const char* name, const char* expr, const char* file, int line);

/// Named invariant check, active in every build type: SYNMOV_INVARIANT(n > 0, "mesh_has_faces").
#define SYNMOV_INVARIANT(cond, name) \
  ((cond) ? (void)0 : ::synmov::invariant_failed(name, #cond, __FILE__, __LINE__))

}  // namespace synmov
