// Where the subcommands may write, and how they stop: one output-folder check used by every
// writer in apps/, and the Ctrl-C (SIGINT / SIGTERM) flag long loops poll between frames or
// steps.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace synmov {
struct Camera;
}

namespace synmov::apps {

/// An output folder (--out). Every file and folder under it is formed by path(), which refuses a
/// name that resolves outside the folder: ".." components, absolute names, or a symlink inside
/// the folder that points elsewhere (resolution follows existing links). Scene ids are checked
/// already (synmov::id_problem); this is the second wall, for whatever forms a name.
class OutputFolder {
 public:
  /// Creates `dir` (and parents) and remembers where it resolves to. Throws Error.
  explicit OutputFolder(const std::filesystem::path& dir);
  /// `relative` under the folder, checked to stay there after resolution. Throws Error.
  std::filesystem::path path(const std::filesystem::path& relative) const;
  /// path(relative), created as a folder (and checked again once it exists). Throws Error.
  std::filesystem::path folder(const std::filesystem::path& relative) const;
  /// Removes temporaries (synmov::is_temporary_name) left in `dir` by a run that was killed;
  /// returns how many. The folder must come from path() or folder().
  int remove_stale_temporaries(const std::filesystem::path& dir) const;
  const std::filesystem::path& given() const { return given_; }
  /// path(relative) for a file this run is about to write: remembered for the manifest.
  std::filesystem::path file(const std::filesystem::path& relative);
  /// Writes the folder's manifest.sha256 (synmov/render/manifest.h) over every file() of this
  /// run, merged with the entries of files an earlier run left there. Call once all are
  /// written.
  void write_manifest() const;
  /// The files recorded by file() so far, relative, '/'-separated, in call order.
  const std::vector<std::string>& written() const { return written_; }

 private:
  std::filesystem::path given_, resolved_;
  std::vector<std::string> written_;  ///< relative, '/'-separated
};

/// Each camera's calibration: <camera>/calibration.json, and OpenCV FileStorage XML in
/// WILDTRACK's layout, calibrations/intrinsic_zero/intr_<camera>.xml and
/// calibrations/extrinsic/extr_<camera>.xml (synmov/render/calibration_io.h). Returns the
/// number of stale temporaries removed from those folders.
int write_camera_calibrations(OutputFolder& out, const std::vector<Camera>& cameras);

/// Progress of long work on stderr: on a terminal a bar redrawn in place (at most 10 times a
/// second), otherwise one line every 10 s of wall time, so a log shows the run is alive. Off
/// when `enabled` is false (--quiet).
class Progress {
 public:
  explicit Progress(bool enabled);
  /// `done` of `total` `unit` (e.g. "images", "simulated s"); `force` draws now (the last one).
  void update(const std::string& what, double done, double total, const char* unit,
              bool force = false);
  /// Ends a bar drawn in place with a newline.
  void finish();

 private:
  bool enabled_, tty_, drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

/// The exit status of a run stopped by a signal: 128 + the signal number, as shells report it.
inline constexpr int kExitInterruptedBase = 128;

/// Installs handlers for SIGINT and SIGTERM that only record the signal: long loops poll
/// interrupted() at frame / step boundaries and stop cleanly there. A second signal ends the
/// process at once. Idempotent.
void install_interrupt_handlers();
/// The signal number received since install_interrupt_handlers(), or 0.
int interrupted();

}  // namespace synmov::apps
