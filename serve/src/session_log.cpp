// The session log: JSON lines (docs/serve.md). Numbers are written by nlohmann::json with 17
// significant digits, so every double reads back to the same bits and a replay applies exactly
// the commands the session applied.
#include "session_log.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

namespace synmov::serve {

using json = nlohmann::json;

namespace {

constexpr int kLogVersion = 1;
// A log line longer than this is not one the server writes (a frame line names at most every
// camera with five channels).
constexpr std::size_t kMaxLineBytes = 1 << 20;

json optional_number(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

}  // namespace

void SessionLogWriter::open(const std::filesystem::path& path, const SessionIdentity& id,
                            int first_frame, int end_frame) {
  if (path.empty()) return;  // no log
  path_ = path;
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw Error("--log " + path.string() + ": cannot create: " + std::strerror(errno));
  json options;
  try {
    options = json::parse(id.options_json);
  } catch (const json::exception& e) {
    throw Error(std::string("session options are not JSON: ") + e.what());
  }
  json h = {{"synmov_serve_log", kLogVersion},
            {"scene", id.scene_path},
            {"scene_sha256", id.scene_sha256},
            {"seed", id.seed},
            {"first_frame", first_frame},
            {"end_frame", end_frame},
            {"options", options}};
  line(h.dump());
}

SessionLogWriter::~SessionLogWriter() {
  if (file_) std::fclose(file_);
}

void SessionLogWriter::line(const std::string& text) {
  if (!file_) return;
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size() ||
      std::fputc('\n', file_) == EOF || std::fflush(file_) != 0)
    throw Error("--log " + path_.string() + ": write failed: " + std::strerror(errno));
}

void SessionLogWriter::camera(const LoggedCamera& c) {
  line(json{{"seq", c.sequence},
            {"frame", c.command.frame},
            {"camera", c.command.camera},
            {"pan", optional_number(c.command.pan)},
            {"tilt", optional_number(c.command.tilt)},
            {"zoom", optional_number(c.command.zoom)}}
           .dump());
}

void SessionLogWriter::person(const LoggedPerson& p) {
  line(json{{"seq", p.sequence},
            {"frame", p.frame},
            {"person", p.id},
            {"kind", p.kind},
            {"x", p.x},
            {"y", p.y},
            {"head_yaw", optional_number(p.head_yaw)},
            {"head_pitch", optional_number(p.head_pitch)},
            {"torso_yaw", optional_number(p.torso_yaw)}}
           .dump());
}

void SessionLogWriter::frame(const LoggedFrame& f) {
  json views = json::object();
  for (const auto& [camera, bits] : f.views) views[camera] = channel_names(bits);
  line(json{{"produced", f.frame}, {"views", views}}.dump());
}

void SessionLogWriter::refused(std::uint64_t sequence, int frame, const std::string& why) {
  line(json{{"refused", sequence}, {"frame", frame}, {"error", why}}.dump());
}

void apply_person_command(World& world, const LoggedPerson& p) {
  PersonCommand c;
  c.id = p.id;
  c.kind = p.kind == 0   ? PersonCommand::Kind::Goal
           : p.kind == 1 ? PersonCommand::Kind::Velocity
                         : PersonCommand::Kind::Release;
  c.target = glm::dvec2(p.x, p.y);
  c.head_yaw = p.head_yaw;
  c.head_pitch = p.head_pitch;
  c.torso_yaw = p.torso_yaw;
  world.command_person(c);
}

namespace {

struct LineReader {
  std::string file;
  int line = 0;
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw Error("session log " + file + ":" + std::to_string(line) +
                (field.empty() ? "" : ": field '" + field + "'") + ": " + what);
  }
  const json& get(const json& j, const char* key) const {
    const auto it = j.find(key);
    if (it == j.end()) fail(key, "missing");
    return *it;
  }
  std::int64_t integer(const json& j, const char* key, std::int64_t lo, std::int64_t hi) const {
    const json& v = get(j, key);
    if (!v.is_number_integer()) fail(key, "expected an integer");
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(hi))
      fail(key, "too large");
    const std::int64_t x = v.get<std::int64_t>();
    if (x < lo || x > hi)
      fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return x;
  }
  std::uint64_t unsigned_integer(const json& j, const char* key) const {
    const json& v = get(j, key);
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<std::int64_t>() >= 0))
      fail(key, "expected a non-negative integer");
    return v.get<std::uint64_t>();
  }
  double number(const json& j, const char* key) const {
    const json& v = get(j, key);
    if (!v.is_number()) fail(key, "expected a number");
    return v.get<double>();
  }
  std::optional<double> optional_number(const json& j, const char* key) const {
    const auto it = j.find(key);
    if (it == j.end() || it->is_null()) return std::nullopt;
    if (!it->is_number()) fail(key, "expected a number or null");
    return it->get<double>();
  }
  std::string string(const json& j, const char* key) const {
    const json& v = get(j, key);
    if (!v.is_string()) fail(key, "expected a string");
    return v.get<std::string>();
  }
};

}  // namespace

SessionLog read_session_log(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("session log " + path.string() + ": cannot read");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  LineReader rd{path.string()};
  SessionLog log;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // the server was killed while writing this line
    ++rd.line;
    const std::string_view body(text.data() + pos, nl - pos);
    pos = nl + 1;
    if (body.size() > kMaxLineBytes) rd.fail("", "line is longer than any the server writes");
    json j;
    try {
      j = json::parse(body);
    } catch (const json::exception& e) {
      rd.fail("", std::string("not JSON: ") + e.what());
    }
    if (!j.is_object()) rd.fail("", "expected a JSON object");
    if (rd.line == 1) {
      if (!j.contains("synmov_serve_log"))
        rd.fail("synmov_serve_log", "missing: not a session log");
      if (rd.integer(j, "synmov_serve_log", 0, 1000000) != kLogVersion)
        rd.fail("synmov_serve_log", "version " + j["synmov_serve_log"].dump() +
                                        "; this synmov reads version " +
                                        std::to_string(kLogVersion));
      log.identity.scene_path = rd.string(j, "scene");
      log.identity.scene_sha256 = rd.string(j, "scene_sha256");
      log.identity.seed = rd.unsigned_integer(j, "seed");
      log.first_frame = int(rd.integer(j, "first_frame", 0, 100000000));
      log.end_frame = int(rd.integer(j, "end_frame", 1, 100000000));
      const json& o = rd.get(j, "options");
      if (!o.is_object()) rd.fail("options", "expected an object");
      log.identity.options_json = o.dump();
      continue;
    }
    if (j.contains("produced")) {
      LoggedFrame f;
      f.frame = int(rd.integer(j, "produced", log.first_frame, log.end_frame - 1));
      const json& v = rd.get(j, "views");
      if (!v.is_object()) rd.fail("views", "expected an object");
      for (const auto& [camera, channels] : v.items()) {
        if (!channels.is_array()) rd.fail("views", "camera '" + camera + "': expected a list");
        std::vector<std::string> names;
        for (const json& c : channels) {
          if (!c.is_string()) rd.fail("views", "camera '" + camera + "': expected channel names");
          names.push_back(c.get<std::string>());
        }
        try {
          f.views.emplace_back(camera, channel_bits(names));
        } catch (const Error& e) {
          rd.fail("views", e.what());
        }
      }
      log.events.emplace_back(std::move(f));
    } else if (j.contains("camera")) {
      LoggedCamera c;
      c.sequence = rd.unsigned_integer(j, "seq");
      c.command.frame = int(rd.integer(j, "frame", log.first_frame, log.end_frame - 1));
      c.command.camera = rd.string(j, "camera");
      c.command.pan = rd.optional_number(j, "pan");
      c.command.tilt = rd.optional_number(j, "tilt");
      c.command.zoom = rd.optional_number(j, "zoom");
      log.events.emplace_back(std::move(c));
    } else if (j.contains("person")) {
      LoggedPerson p;
      p.sequence = rd.unsigned_integer(j, "seq");
      p.frame = int(rd.integer(j, "frame", log.first_frame, log.end_frame - 1));
      p.id = std::uint16_t(rd.integer(j, "person", 0, 65535));
      p.kind = int(rd.integer(j, "kind", 0, 2));
      p.x = rd.number(j, "x");
      p.y = rd.number(j, "y");
      p.head_yaw = rd.optional_number(j, "head_yaw");
      p.head_pitch = rd.optional_number(j, "head_pitch");
      p.torso_yaw = rd.optional_number(j, "torso_yaw");
      log.events.emplace_back(std::move(p));
    } else if (j.contains("refused")) {
      // Information for people reading the log: the replay's world refuses it the same way.
    } else {
      rd.fail("", "not a header, command, refusal or frame line");
    }
  }
  if (rd.line == 0) throw Error("session log " + path.string() + ": empty (no header line)");
  return log;
}

}  // namespace synmov::serve
