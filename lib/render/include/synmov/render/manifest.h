// synmov render: SHA-256 manifests of output folders, so that a sequence reproduced on another
// machine can be checked file by file (`synmov verify DIR`).
//
// Format: that of GNU sha256sum, one line per file, "<64 hex digits>  <path>\n", the path
// relative to the folder with '/' separators, lines sorted bytewise by path. So
// `cd DIR && sha256sum -c manifest.sha256` checks a folder without synmov.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace synmov {

/// The manifest's file name, at the top of the folder it describes.
inline constexpr const char* kManifestName = "manifest.sha256";

struct ManifestEntry {
  std::string path;    ///< relative to the folder, '/'-separated, no "." or ".." components
  std::string sha256;  ///< lower-case hex, 64 digits
};

/// Reads a manifest. Throws Error naming the file and line on a malformed line, a path that
/// leaves the folder, or a path given twice.
std::vector<ManifestEntry> read_manifest(const std::filesystem::path& manifest);

/// Hashes `files` (paths relative to `root`, each written completely) and writes
/// root/manifest.sha256 atomically. Entries of an existing manifest for files not in `files`
/// are kept while those files still exist, so a run that adds frames to a folder extends its
/// manifest. Throws Error naming the file that cannot be hashed.
void write_manifest(const std::filesystem::path& root, const std::vector<std::string>& files);

/// The same, with `known` entries whose hashes the caller has just checked against the files
/// (synmov dataset merge verifies every shard's files first), so they are not read again.
void write_manifest(const std::filesystem::path& root, const std::vector<ManifestEntry>& known,
                    const std::vector<std::string>& files);

/// What verify_manifest found.
struct ManifestCheck {
  std::size_t checked = 0;             ///< entries whose file matched
  std::vector<std::string> missing;    ///< listed, not there
  std::vector<std::string> differing;  ///< listed, there, another hash
  /// Regular files under the folder that the manifest does not list (temporaries and the
  /// manifest itself excepted).
  std::vector<std::string> unlisted;
  bool ok(bool allow_unlisted = false) const {
    return missing.empty() && differing.empty() && (allow_unlisted || unlisted.empty());
  }
};

/// Checks every entry of root/manifest.sha256 against the folder's files. Throws Error when the
/// manifest is missing or malformed.
ManifestCheck verify_manifest(const std::filesystem::path& root);

}  // namespace synmov
