// The session log's writer (serve.h describes the file; docs/serve.md its lines).
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "synmov/serve.h"

namespace synmov::serve {

/// Appends JSON lines, each flushed to the kernel as soon as it is written (a crash of the
/// server loses nothing written before it). No log when the path is "".
class SessionLogWriter {
 public:
  SessionLogWriter() = default;
  /// Creates (truncates) the file and writes the header. Throws Error naming the file.
  void open(const std::filesystem::path& path, const SessionIdentity& identity, int first_frame,
            int end_frame);
  ~SessionLogWriter();
  void camera(const LoggedCamera& c);
  void person(const LoggedPerson& p);
  void frame(const LoggedFrame& f);
  /// A command the world refused when it was applied (replay refuses it the same way).
  void refused(std::uint64_t sequence, int frame, const std::string& why);

 private:
  void line(const std::string& text);
  std::FILE* file_ = nullptr;
  std::filesystem::path path_;
};

}  // namespace synmov::serve
