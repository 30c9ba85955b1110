// SHA-256 manifests in sha256sum's format (manifest.h).
#include "synmov/render/manifest.h"

#include <algorithm>
#include <fstream>
#include <map>

#include "synmov/base.h"
#include "synmov/render/image_io.h"

namespace synmov {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kHexDigits = 64;

// A path a manifest may hold: relative, '/'-separated, no empty, "." or ".." component, and no
// character sha256sum would escape (backslash, newline): our outputs never have them.
const char* path_problem(const std::string& p) {
  if (p.empty()) return "an empty path";
  if (p.front() == '/') return "an absolute path";
  if (p.find('\\') != std::string::npos || p.find('\n') != std::string::npos ||
      p.find('\r') != std::string::npos)
    return "a path with a backslash or line break";
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t end = std::min(p.find('/', start), p.size());
    const std::string part = p.substr(start, end - start);
    if (part.empty() || part == "." || part == "..") return "a path with an empty, . or .. part";
    start = end + 1;
  }
  return nullptr;
}

bool is_hex(const std::string& s) {
  return s.size() == kHexDigits && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

}  // namespace

std::vector<ManifestEntry> read_manifest(const fs::path& manifest) {
  std::ifstream f(manifest, std::ios::binary);
  if (!f) throw Error(manifest.string() + ": cannot open the manifest");
  std::vector<ManifestEntry> out;
  std::map<std::string, int> seen;
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    const std::string where = manifest.string() + ":" + std::to_string(n) + ": ";
    // sha256sum's text mode: hash, two characters (space and ' ' or '*'), path.
    if (line.size() < kHexDigits + 3 || line[kHexDigits] != ' ' ||
        (line[kHexDigits + 1] != ' ' && line[kHexDigits + 1] != '*'))
      throw Error(where + "expected '<64 hex digits>  <path>'");
    ManifestEntry e{line.substr(kHexDigits + 2), line.substr(0, kHexDigits)};
    if (!is_hex(e.sha256)) throw Error(where + "the hash is not 64 lower-case hex digits");
    if (const char* why = path_problem(e.path)) throw Error(where + "'" + e.path + "' is " + why);
    if (const auto [it, fresh] = seen.emplace(e.path, n); !fresh)
      throw Error(where + "'" + e.path + "' is listed already on line " +
                  std::to_string(it->second));
    out.push_back(std::move(e));
  }
  if (f.bad()) throw Error(manifest.string() + ": read error");
  return out;
}

void write_manifest(const fs::path& root, const std::vector<std::string>& files) {
  write_manifest(root, {}, files);
}

void write_manifest(const fs::path& root, const std::vector<ManifestEntry>& known,
                    const std::vector<std::string>& files) {
  std::map<std::string, std::string> entries;
  const fs::path existing = root / kManifestName;
  if (fs::exists(existing))
    for (ManifestEntry& e : read_manifest(existing))
      if (fs::is_regular_file(root / e.path)) entries[e.path] = std::move(e.sha256);
  for (const ManifestEntry& e : known) {
    if (const char* why = path_problem(e.path))
      throw Error("write_manifest: '" + e.path + "' is " + why);
    if (!is_hex(e.sha256)) throw Error("write_manifest: '" + e.path + "': not a SHA-256");
    entries[e.path] = e.sha256;
  }
  for (const std::string& p : files) {
    if (const char* why = path_problem(p)) throw Error("write_manifest: '" + p + "' is " + why);
    entries[p] = sha256_file(root / p);
  }
  std::string text;
  for (const auto& [path, hash] : entries) text += hash + "  " + path + "\n";  // map: bytewise
  write_file_atomic(existing, text);
}

ManifestCheck verify_manifest(const fs::path& root) {
  const fs::path manifest = root / kManifestName;
  if (!fs::is_regular_file(manifest))
    throw Error(manifest.string() + ": no manifest (written by synmov render / dataset)");
  ManifestCheck check;
  std::map<std::string, int> listed;
  for (const ManifestEntry& e : read_manifest(manifest)) {
    listed[e.path] = 1;
    const fs::path p = root / e.path;
    if (!fs::is_regular_file(p))
      check.missing.push_back(e.path);
    else if (sha256_file(p) != e.sha256)
      check.differing.push_back(e.path);
    else
      ++check.checked;
  }
  std::vector<std::string> all;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    if (!it->is_regular_file()) continue;
    const std::string rel = fs::relative(it->path(), root).generic_string();
    if (rel == kManifestName || is_temporary_name(it->path().filename().string())) continue;
    if (!listed.count(rel)) all.push_back(rel);
  }
  std::sort(all.begin(), all.end());
  check.unlisted = std::move(all);
  return check;
}

}  // namespace synmov
