// JSON scene files to synmov::Scene. The grammar checks live here (types, unknown and missing
// keys, number ranges, sizes); cross-references and geometry are checked by validate_scene.
// Every error is a SceneError whose json_path is a JSON pointer into the file.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <sstream>

#include "scene_internal.h"

namespace synmov {

using json = nlohmann::json;
using namespace scene_detail;

namespace scene_detail {
std::string pointer_token(std::string_view key) {
  std::string s;
  s.reserve(key.size());
  for (char c : key) {
    if (c == '~')
      s += "~0";
    else if (c == '/')
      s += "~1";
    else
      s += c;
  }
  return s;
}
}  // namespace scene_detail

namespace {

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string child(const std::string& path, std::string_view key) {
  return path + "/" + pointer_token(key);
}
std::string child(const std::string& path, std::size_t index) {
  return path + "/" + std::to_string(index);
}

// Builds the DOM through SAX events so that nesting depth and duplicate keys are rejected with
// a path (nlohmann's own DOM parser keeps the last duplicate silently).
class DomBuilder final : public nlohmann::json_sax<json> {
 public:
  json root;
  std::string error_path, error_reason;

  bool null() override { return put(json(nullptr)); }
  bool boolean(bool v) override { return put(json(v)); }
  bool number_integer(number_integer_t v) override { return put(json(v)); }
  bool number_unsigned(number_unsigned_t v) override { return put(json(v)); }
  bool number_float(number_float_t v, const string_t&) override { return put(json(v)); }
  bool string(string_t& v) override { return put(json(std::move(v))); }
  bool binary(binary_t&) override { return fail(path(), "binary values are not JSON text"); }
  bool start_object(std::size_t) override { return open(json::object()); }
  bool start_array(std::size_t) override { return open(json::array()); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    json& obj = *open_.back().value;
    if (obj.contains(k)) return fail(child(path(), k), "duplicate key '" + k + "'");
    pending_key_ = k;
    pending_ = &obj[k];
    return true;
  }
  explicit DomBuilder(std::string_view text) : text_(text) {}

  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception& ex) override {
    std::string what = ex.what();
    // Drop nlohmann's "[json.exception.parse_error.101] " prefix.
    if (const auto p = what.find("] "); what.rfind("[json.exception", 0) == 0 && p != what.npos)
      what = what.substr(p + 2);
    // Syntax errors already say "parse error at line L, column C"; others (number overflow)
    // get the position from the byte offset nlohmann reports.
    if (what.find("line ") == what.npos) {
      std::size_t line = 1, column = 0;
      const std::size_t end = std::min(position, text_.size());
      for (std::size_t i = 0; i < end; ++i) {
        if (text_[i] == '\n')
          ++line, column = 0;
        else
          ++column;
      }
      what = "at line " + std::to_string(line) + ", column " + std::to_string(column) + ": " + what;
    }
    return fail("", "JSON syntax error: " + what);
  }

 private:
  struct Open {
    json* value;
    std::string token;  // how the parent reaches it
  };
  std::string_view text_;
  std::vector<Open> open_;
  json* pending_ = nullptr;
  std::string pending_key_;

  std::string path() const {
    std::string p;
    for (std::size_t i = 1; i < open_.size(); ++i) p += "/" + pointer_token(open_[i].token);
    return p;
  }
  bool fail(std::string p, std::string reason) {
    if (error_reason.empty()) error_path = std::move(p), error_reason = std::move(reason);
    return false;
  }
  // The slot the next value goes into, and the token that names it.
  json* slot(std::string& token) {
    if (open_.empty()) return &root;
    json& top = *open_.back().value;
    if (top.is_array()) {
      token = std::to_string(top.size());
      top.push_back(nullptr);
      return &top.back();
    }
    token = pending_key_;
    return pending_;
  }
  bool put(json v) {
    std::string token;
    *slot(token) = std::move(v);
    return true;
  }
  bool open(json v) {
    if (open_.size() >= std::size_t(kMaxJsonDepth))
      return fail(path(), "nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    std::string token;
    json* s = slot(token);
    *s = std::move(v);
    // Pointers into a parent array stay valid while this child is open: nothing is appended to
    // the parent until the child closes.
    open_.push_back({s, std::move(token)});
    return true;
  }
  bool close() {
    open_.pop_back();
    return true;
  }
};

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  // Reasons quote the file's keys and strings: escaped, so they cannot drive the terminal.
  [[noreturn]] void fail(const std::string& path, const std::string& reason) const {
    throw SceneError(file_, printable(path), printable(reason));
  }
  const std::string& file() const { return file_; }

  void expect_object(const json& j, const std::string& path,
                     std::initializer_list<std::string_view> allowed) const {
    if (!j.is_object()) fail(path, std::string("expected an object, got ") + j.type_name());
    for (const auto& [k, v] : j.items()) {
      bool known = false;
      for (std::string_view a : allowed) known = known || a == k;
      if (!known) {
        std::string list;
        for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(child(path, k), "unknown key '" + k + "' (allowed here: " + list + ")");
      }
    }
  }
  const json& required(const json& obj, const std::string& path, const char* key) const {
    const auto it = obj.find(key);
    if (it == obj.end()) fail(path, std::string("missing required key '") + key + "'");
    return *it;
  }
  const json* optional(const json& obj, const char* key) const {
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  const json& array(const json& j, const std::string& path, std::size_t max_size) const {
    if (!j.is_array()) fail(path, std::string("expected an array, got ") + j.type_name());
    if (j.size() > max_size)
      fail(path, "array has " + std::to_string(j.size()) + " entries; the limit is " +
                     std::to_string(max_size));
    return j;
  }
  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, std::string("expected a number, got ") + j.type_name());
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "number is not finite");
    return v;
  }
  // Closed range [lo, hi] unless open_lo: (lo, hi].
  double number(const json& j, const std::string& path, double lo, double hi,
                bool open_lo = false) const {
    const double v = number(j, path);
    if (open_lo ? !(v > lo) : !(v >= lo))
      fail(path,
           "must be " + std::string(open_lo ? "> " : ">= ") + fmt(lo) + " (got " + fmt(v) + ")");
    if (!(v <= hi)) fail(path, "must be <= " + fmt(hi) + " (got " + fmt(v) + ")");
    return v;
  }
  double number_or(const json& obj, const std::string& path, const char* key, double def, double lo,
                   double hi, bool open_lo = false) const {
    const json* j = optional(obj, key);
    return j ? number(*j, child(path, key), lo, hi, open_lo) : def;
  }
  std::int64_t integer(const json& j, const std::string& path, std::int64_t lo,
                       std::int64_t hi) const {
    // JSON does not tell 640 from 640.0; accept a float only when it is integral and in range.
    if (j.is_number_float()) {
      const double d = j.get<double>();
      if (!(d == std::floor(d)) || !(d >= double(lo) && d <= double(hi)))
        fail(path, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                       "], got " + fmt(d));
      return std::int64_t(d);
    }
    if (!j.is_number_integer())
      fail(path, std::string("expected an integer, got ") + j.type_name());
    if (j.is_number_unsigned() && j.get<std::uint64_t>() > std::uint64_t(hi))
      fail(path, "must be <= " + std::to_string(hi));
    const std::int64_t v = j.get<std::int64_t>();
    if (v < lo) fail(path, "must be >= " + std::to_string(lo) + " (got " + std::to_string(v) + ")");
    if (v > hi) fail(path, "must be <= " + std::to_string(hi) + " (got " + std::to_string(v) + ")");
    return v;
  }
  std::string string(const json& j, const std::string& path, std::size_t max_len) const {
    if (!j.is_string()) fail(path, std::string("expected a string, got ") + j.type_name());
    const std::string& s = j.get_ref<const std::string&>();
    if (s.size() > max_len)
      fail(path, "string is " + std::to_string(s.size()) + " bytes; the limit is " +
                     std::to_string(max_len));
    return s;
  }
  // Ids name objects ("exhibit/<id>") and files: synmov::id_problem says which are allowed.
  std::string id(const json& j, const std::string& path) const {
    std::string s = string(j, path, kMaxIdLength);
    if (std::string problem = id_problem(s); !problem.empty()) fail(path, std::move(problem));
    return s;
  }
  template <int N>
  glm::vec<N, double> vec(const json& j, const std::string& path, double lo, double hi) const {
    if (!j.is_array() || j.size() != std::size_t(N))
      fail(path, "expected an array of " + std::to_string(N) + " numbers" +
                     (j.is_array() ? ", got " + std::to_string(j.size()) + " entries"
                                   : std::string(", got ") + j.type_name()));
    glm::vec<N, double> v;
    for (int i = 0; i < N; ++i)
      v[i] = number(j[std::size_t(i)], child(path, std::size_t(i)), lo, hi);
    return v;
  }
  glm::dvec2 point2(const json& j, const std::string& path) const {
    return vec<2>(j, path, -kMaxCoordinate, kMaxCoordinate);
  }
  glm::dvec3 point3(const json& j, const std::string& path) const {
    return vec<3>(j, path, -kMaxCoordinate, kMaxCoordinate);
  }
  glm::vec3 colour(const json& obj, const std::string& path, const char* key, glm::vec3 def,
                   double hi) const {
    const json* j = optional(obj, key);
    if (!j) return def;
    return glm::vec3(vec<3>(*j, child(path, key), 0.0, hi));
  }

 private:
  std::string file_;
};

void parse_room(const Reader& rd, const json& j, const std::string& path, Room& room) {
  rd.expect_object(j, path, {"id", "polygon", "floor_albedo", "wall_albedo", "ceiling_albedo"});
  room.id = rd.id(rd.required(j, path, "id"), child(path, "id"));
  const std::string pp = child(path, "polygon");
  const json& poly = rd.array(rd.required(j, path, "polygon"), pp, kMaxPolygonVertices);
  for (std::size_t i = 0; i < poly.size(); ++i)
    room.polygon.push_back(rd.point2(poly[i], child(pp, i)));
  room.floor_albedo = rd.colour(j, path, "floor_albedo", room.floor_albedo, 1.0);
  room.wall_albedo = rd.colour(j, path, "wall_albedo", room.wall_albedo, 1.0);
  room.ceiling_albedo = rd.colour(j, path, "ceiling_albedo", room.ceiling_albedo, 1.0);
}

void parse_door(const Reader& rd, const json& j, const std::string& path, Door& door) {
  rd.expect_object(j, path, {"id", "at", "width", "height"});
  door.id = rd.id(rd.required(j, path, "id"), child(path, "id"));
  door.at = rd.point2(rd.required(j, path, "at"), child(path, "at"));
  door.width = rd.number_or(j, path, "width", door.width, kMinSize, 100.0);
  door.height = rd.number_or(j, path, "height", door.height, kMinSize, 100.0);
}

void parse_exhibit(const Reader& rd, const json& j, const std::string& path, Exhibit& ex) {
  rd.expect_object(j, path,
                   {"id", "kind", "room", "at", "size", "height", "yaw", "labels", "albedo"});
  ex.id = rd.id(rd.required(j, path, "id"), child(path, "id"));
  const std::string kind = rd.string(rd.required(j, path, "kind"), child(path, "kind"), 64);
  if (kind == "pedestal")
    ex.kind = ExhibitKind::Pedestal;
  else if (kind == "painting")
    ex.kind = ExhibitKind::Painting;
  else
    rd.fail(child(path, "kind"), "unknown exhibit kind '" + kind + "' (pedestal, painting)");
  const bool painting = ex.kind == ExhibitKind::Painting;
  ex.room = rd.id(rd.required(j, path, "room"), child(path, "room"));
  ex.at = rd.point2(rd.required(j, path, "at"), child(path, "at"));
  ex.size = painting ? glm::dvec2(1.0, 0.7) : glm::dvec2(0.6, 0.6);
  if (const json* s = rd.optional(j, "size")) {
    ex.size = rd.vec<2>(*s, child(path, "size"), kMinSize, 100.0);
  }
  ex.height = rd.number_or(j, path, "height", painting ? 1.6 : 1.0, kMinSize, 100.0);
  if (const json* y = rd.optional(j, "yaw")) {
    if (painting)
      rd.fail(child(path, "yaw"), "yaw applies to pedestals only (a painting faces into its room)");
    ex.yaw = rd.number(*y, child(path, "yaw"), -1000.0, 1000.0);
  }
  if (const json* l = rd.optional(j, "labels")) {
    const std::string lp = child(path, "labels");
    rd.array(*l, lp, kMaxLabels);
    for (std::size_t i = 0; i < l->size(); ++i) {
      std::string s = rd.string((*l)[i], child(lp, i), kMaxIdLength);
      if (s.empty()) rd.fail(child(lp, i), "label must not be empty");
      ex.labels.push_back(std::move(s));
    }
  }
  ex.albedo = rd.colour(j, path, "albedo", ex.albedo, 1.0);
}

// Where 1 / (c + l d + q d^2) falls to kDefaultRadiusFalloff of its value at d = 0 (at d = 1
// when c is 0), bounded to [kMinLightRadius, kMaxLightRadius]; kMaxLightRadius when it never
// falls that far (constant attenuation only).
double default_light_radius(const PointLight& l) {
  const double c = l.constant, lin = l.linear, q = l.quadratic;
  const double ref = c > 0.0 ? c : c + lin + q;
  const double target = ref / kDefaultRadiusFalloff;  // c + l d + q d^2 = target
  double r = kMaxLightRadius;
  if (q > 0.0)
    r = (-lin + std::sqrt(lin * lin + 4.0 * q * (target - c))) / (2.0 * q);
  else if (lin > 0.0)
    r = (target - c) / lin;
  return std::clamp(r, kMinLightRadius, kMaxLightRadius);
}

void parse_light(const Reader& rd, const json& j, const std::string& path, PointLight& l) {
  rd.expect_object(j, path, {"id", "position", "intensity", "attenuation", "radius"});
  l.id = rd.id(rd.required(j, path, "id"), child(path, "id"));
  l.position = rd.point3(rd.required(j, path, "position"), child(path, "position"));
  l.intensity = rd.colour(j, path, "intensity", l.intensity, kMaxIntensity);
  if (const json* a = rd.optional(j, "attenuation")) {
    const glm::dvec3 att = rd.vec<3>(*a, child(path, "attenuation"), 0.0, 1.0e6);
    if (!(att.x + att.y + att.z > 0.0))
      rd.fail(child(path, "attenuation"), "attenuation [c, l, q] must not be all zero");
    l.constant = float(att.x), l.linear = float(att.y), l.quadratic = float(att.z);
  }
  if (const json* r = rd.optional(j, "radius")) {
    l.radius = rd.number(*r, child(path, "radius"), kMinLightRadius, kMaxLightRadius);
  } else {
    l.radius = default_light_radius(l);
  }
}

// A camera's "ptz" section (docs/scene-format.md): angles in degrees in the file, radians in
// PtzSpec. The home pose (0, 0, zoom 1) must be inside the limits.
PtzSpec parse_ptz(const Reader& rd, const json& j, const std::string& path) {
  rd.expect_object(
      j, path,
      {"pan_deg", "tilt_deg", "zoom", "pan_speed_deg", "tilt_speed_deg", "zoom_speed", "script"});
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  PtzSpec s;
  const auto range = [&](const char* key, double lo, double hi, double home) {
    const std::string kp = child(path, key);
    const glm::dvec2 v = rd.vec<2>(rd.required(j, path, key), kp, lo, hi);
    if (!(v[0] <= v[1]))
      rd.fail(kp, "min must be <= max (got [" + fmt(v[0]) + ", " + fmt(v[1]) + "])");
    if (!(v[0] <= home && home <= v[1]))
      rd.fail(kp, "the range must hold the home pose " + fmt(home) + " (the camera's own R, t, K)");
    return std::array<double, 2>{v[0], v[1]};
  };
  // The file's ranges, degrees for the angles: key-frames are checked against them as written.
  const std::array<double, 2> pan_deg = range("pan_deg", -360.0, 360.0, 0.0);
  const std::array<double, 2> tilt_deg = range("tilt_deg", -89.0, 89.0, 0.0);
  s.pan = {pan_deg[0] * kDeg, pan_deg[1] * kDeg};
  s.tilt = {tilt_deg[0] * kDeg, tilt_deg[1] * kDeg};
  s.zoom = range("zoom", 0.05, 100.0, 1.0);
  s.pan_speed = kDeg * rd.number_or(j, path, "pan_speed_deg", 0.0, 0.0, 3600.0);
  s.tilt_speed = kDeg * rd.number_or(j, path, "tilt_speed_deg", 0.0, 0.0, 3600.0);
  s.zoom_speed = rd.number_or(j, path, "zoom_speed", 0.0, 0.0, 100.0);
  if (const json* sc = rd.optional(j, "script")) {
    const std::string sp = child(path, "script");
    rd.array(*sc, sp, 100000);
    for (std::size_t i = 0; i < sc->size(); ++i) {
      const std::string kp = child(sp, i);
      const json& k = (*sc)[i];
      rd.expect_object(k, kp, {"frame", "pan_deg", "tilt_deg", "zoom"});
      PtzKey key;
      key.frame = int(rd.integer(rd.required(k, kp, "frame"), child(kp, "frame"), 0, 100000000));
      if (!s.script.empty() && !(key.frame > s.script.back().frame))
        rd.fail(child(kp, "frame"), "key-frames must be in strictly increasing frame order (got " +
                                        std::to_string(key.frame) + " after " +
                                        std::to_string(s.script.back().frame) + ")");
      if (const json* v = rd.optional(k, "pan_deg"))
        key.pan = kDeg * rd.number(*v, child(kp, "pan_deg"), pan_deg[0], pan_deg[1]);
      if (const json* v = rd.optional(k, "tilt_deg"))
        key.tilt = kDeg * rd.number(*v, child(kp, "tilt_deg"), tilt_deg[0], tilt_deg[1]);
      if (const json* v = rd.optional(k, "zoom"))
        key.zoom = rd.number(*v, child(kp, "zoom"), s.zoom[0], s.zoom[1]);
      if (!key.pan && !key.tilt && !key.zoom)
        rd.fail(kp, "a key-frame needs at least one of pan_deg, tilt_deg, zoom");
      s.script.push_back(key);
    }
  }
  return s;
}

void parse_camera(const Reader& rd, const json& j, const std::string& path, Camera& cam) {
  rd.expect_object(j, path,
                   {"id", "width", "height", "near", "distortion", "K", "R", "t", "position",
                    "look_at", "hfov_deg", "ptz"});
  cam.id = rd.id(rd.required(j, path, "id"), child(path, "id"));
  if (const json* w = rd.optional(j, "width"))
    cam.width = int(rd.integer(*w, child(path, "width"), 1, ::synmov::kMaxImageSide));
  if (const json* h = rd.optional(j, "height"))
    cam.height = int(rd.integer(*h, child(path, "height"), 1, ::synmov::kMaxImageSide));
  cam.near = rd.number_or(j, path, "near", cam.near, 0.0, 100.0, true);
  if (const json* d = rd.optional(j, "distortion")) {
    const std::string dp = child(path, "distortion");
    if (!d->is_array() || d->size() != 5)
      rd.fail(dp, "expected an array of 5 numbers [k1, k2, p1, p2, k3]");
    for (std::size_t i = 0; i < 5; ++i)
      cam.distortion[i] = rd.number((*d)[i], child(dp, i), -1e3, 1e3);
  }
  const char* kr[] = {"K", "R", "t"};
  const char* la[] = {"position", "look_at", "hfov_deg"};
  const char* first_kr = nullptr;
  const char* first_la = nullptr;
  for (const char* k : kr)
    if (!first_kr && j.contains(k)) first_kr = k;
  for (const char* k : la)
    if (!first_la && j.contains(k)) first_la = k;
  if (first_kr && first_la)
    rd.fail(child(path, first_la), std::string("camera mixes the K/R/t form with the "
                                               "position/look_at/hfov_deg form ('") +
                                       first_kr + "' and '" + first_la + "')");
  if (!first_kr && !first_la)
    rd.fail(path,
            "missing required key 'K' (with 'R' and 't'), or 'position' (with 'look_at' "
            "and 'hfov_deg')");
  if (first_kr) {
    const std::string kp = child(path, "K");
    const json& K = rd.required(j, path, "K");
    if (!K.is_array() || K.size() != 4)
      rd.fail(kp, "expected an array of 4 numbers [fx, fy, cx, cy]");
    cam.fx = rd.number(K[0], child(kp, 0));
    if (!(cam.fx > 0.0)) rd.fail(child(kp, 0), "fx must be > 0 (got " + fmt(cam.fx) + ")");
    cam.fy = rd.number(K[1], child(kp, 1));
    if (!(cam.fy > 0.0)) rd.fail(child(kp, 1), "fy must be > 0 (got " + fmt(cam.fy) + ")");
    if (cam.fx > 1e7) rd.fail(child(kp, 0), "fx must be <= 1e7");
    if (cam.fy > 1e7) rd.fail(child(kp, 1), "fy must be <= 1e7");
    cam.cx = rd.number(K[2], child(kp, 2), -1e6, 1e6);
    cam.cy = rd.number(K[3], child(kp, 3), -1e6, 1e6);
    const std::string rp = child(path, "R");
    const json& R = rd.required(j, path, "R");
    if (!R.is_array() || R.size() != 3) rd.fail(rp, "expected 3 rows of 3 numbers");
    for (std::size_t r = 0; r < 3; ++r) {
      const glm::dvec3 row = rd.vec<3>(R[r], child(rp, r), -2.0, 2.0);
      // glm is column-major: element (row r, column c) is R[c][r].
      for (int c = 0; c < 3; ++c) cam.R[c][int(r)] = row[c];
    }
    cam.t = rd.vec<3>(rd.required(j, path, "t"), child(path, "t"), -1e5, 1e5);
  } else {
    const glm::dvec3 pos = rd.point3(rd.required(j, path, "position"), child(path, "position"));
    const glm::dvec3 target = rd.point3(rd.required(j, path, "look_at"), child(path, "look_at"));
    const double hfov = rd.number(rd.required(j, path, "hfov_deg"), child(path, "hfov_deg"));
    if (!(hfov >= kMinHfovDeg && hfov <= 170.0))
      rd.fail(child(path, "hfov_deg"), "hfov_deg must be in [0.1, 170] (got " + fmt(hfov) + ")");
    // Camera::look_at's conditions, reported with the field's pointer.
    const glm::dvec3 f = target - pos;
    const double len = glm::length(f);
    if (!(len > kLookAtMinDistance))
      rd.fail(child(path, "look_at"), "look_at coincides with position");
    if (!(glm::length(glm::cross(f / len, glm::dvec3(0, 0, 1))) > kLookAtMinSine))
      rd.fail(child(path, "look_at"), "view direction is parallel to world up (+z); tilt it");
    cam.look_at(pos, target);
    const double pi = 3.14159265358979323846;
    cam.fx = cam.fy = 0.5 * cam.width / det::tan(0.5 * hfov * pi / 180.0);
    cam.cx = 0.5 * (cam.width - 1);
    cam.cy = 0.5 * (cam.height - 1);
  }
  if (const json* p = rd.optional(j, "ptz")) cam.ptz = parse_ptz(rd, *p, child(path, "ptz"));
}

void parse_group(const Reader& rd, const json& j, const std::string& path, VisitorGroup& g) {
  rd.expect_object(
      j, path,
      {"id", "size", "tastes", "strategy", "entry_time", "entry_door", "time_budget", "speed"});
  g.id = rd.id(rd.required(j, path, "id"), child(path, "id"));
  if (const json* s = rd.optional(j, "size"))
    g.size = int(rd.integer(*s, child(path, "size"), 1, 1000));
  if (const json* t = rd.optional(j, "tastes")) {
    const std::string tp = child(path, "tastes");
    if (!t->is_object()) rd.fail(tp, std::string("expected an object, got ") + t->type_name());
    if (t->size() > kMaxEntities) rd.fail(tp, "too many tastes");
    for (const auto& [label, w] : t->items()) {
      if (label.empty() || label.size() > kMaxIdLength)
        rd.fail(child(tp, label), "taste label must be 1 to 64 characters");
      g.tastes[label] = rd.number(w, child(tp, label), 0.0, 1.0);
    }
  }
  if (const json* s = rd.optional(j, "strategy")) {
    const std::string v = rd.string(*s, child(path, "strategy"), 64);
    if (v == "casual")
      g.strategy = VisitStrategy::Casual;
    else if (v == "time_limited")
      g.strategy = VisitStrategy::TimeLimited;
    else if (v == "planned")
      g.strategy = VisitStrategy::Planned;
    else
      rd.fail(child(path, "strategy"),
              "unknown strategy '" + v + "' (casual, time_limited, planned)");
  }
  g.entry_time = rd.number_or(j, path, "entry_time", g.entry_time, 0.0, kMaxSceneSeconds);
  g.entry_door = rd.id(rd.required(j, path, "entry_door"), child(path, "entry_door"));
  g.time_budget = rd.number_or(j, path, "time_budget", g.time_budget, 0.0, kMaxSceneSeconds, true);
  g.speed = rd.number_or(j, path, "speed", g.speed, 0.0, kMaxSpeed, true);
}

void parse_person(const Reader& rd, const json& j, const std::string& path, PersonPlacement& p) {
  rd.expect_object(j, path, {"id", "at", "heading", "velocity", "route", "speed", "repeat"});
  p.id = rd.id(rd.required(j, path, "id"), child(path, "id"));
  p.at = rd.point2(rd.required(j, path, "at"), child(path, "at"));
  p.heading = rd.number_or(j, path, "heading", 0.0, -1000.0, 1000.0);
  if (const json* v = rd.optional(j, "velocity")) {
    p.velocity = rd.vec<2>(*v, child(path, "velocity"), -kMaxSpeed, kMaxSpeed);
    if (glm::length(p.velocity) > kMaxSpeed)
      rd.fail(child(path, "velocity"), "speed must be <= 10 m/s");
  }
  if (const json* r = rd.optional(j, "route")) {
    const std::string rp = child(path, "route");
    if (rd.optional(j, "velocity"))
      rd.fail(rp, "a person has either a velocity or a route, not both");
    rd.array(*r, rp, kMaxRouteWaypoints);
    if (r->empty()) rd.fail(rp, "a route needs at least one waypoint");
    for (std::size_t k = 0; k < r->size(); ++k) p.route.push_back(rd.point2((*r)[k], child(rp, k)));
  }
  if (p.route.empty() && (rd.optional(j, "speed") || rd.optional(j, "repeat")))
    rd.fail(child(path, rd.optional(j, "speed") ? "speed" : "repeat"),
            "speed and repeat belong to a route (this person has none)");
  p.speed = rd.number_or(j, path, "speed", p.speed, 0.0, kMaxSpeed, true);
  if (const json* s = rd.optional(j, "repeat")) {
    const std::string v = rd.string(*s, child(path, "repeat"), 64);
    if (v == "loop")
      p.repeat = RouteRepeat::Loop;
    else if (v == "back_and_forth")
      p.repeat = RouteRepeat::BackAndForth;
    else if (v == "once")
      p.repeat = RouteRepeat::Once;
    else
      rd.fail(child(path, "repeat"), "unknown repeat '" + v + "' (loop, back_and_forth, once)");
  }
}

template <class T, class F>
void parse_list(const Reader& rd, const json& parent, const std::string& ppath, const char* key,
                std::vector<T>& out, F parse_one) {
  const json* j = rd.optional(parent, key);
  if (!j) return;
  const std::string path = child(ppath, key);
  rd.array(*j, path, kMaxEntities);
  out.resize(j->size());
  for (std::size_t i = 0; i < j->size(); ++i) parse_one(rd, (*j)[i], child(path, i), out[i]);
}

}  // namespace

Scene parse_scene(std::string_view text, std::string_view source_name) {
  const Reader rd{std::string(source_name)};
  if (text.size() > kMaxSceneBytes)
    rd.fail("", "scene text is " + std::to_string(text.size()) + " bytes; the limit is " +
                    std::to_string(kMaxSceneBytes));
  DomBuilder dom(text);
  const bool ok = json::sax_parse(text.begin(), text.end(), &dom, json::input_format_t::json,
                                  /*strict=*/true, /*ignore_comments=*/false);
  if (!ok || !dom.error_reason.empty())
    rd.fail(dom.error_path, dom.error_reason.empty() ? "JSON syntax error" : dom.error_reason);
  const json& root = dom.root;

  Scene s;
  s.source = std::string(source_name);
  rd.expect_object(root, "",
                   {"name", "seed", "fps", "ambient", "floor_plan", "exhibits", "lights", "cameras",
                    "groups", "people"});
  s.name = "untitled";
  if (const json* n = rd.optional(root, "name")) s.name = rd.string(*n, "/name", kMaxNameLength);
  if (const json* seed = rd.optional(root, "seed")) {
    if (!seed->is_number_integer() ||
        (!seed->is_number_unsigned() && seed->get<std::int64_t>() < 0))
      rd.fail("/seed", "seed must be an integer in [0, 2^64)");
    s.seed = seed->get<std::uint64_t>();
  }
  // The range (and why) is the validator's: scenes built in code pass there too.
  if (const json* f = rd.optional(root, "fps")) s.fps = rd.number(*f, "/fps");
  s.ambient = rd.colour(root, "", "ambient", s.ambient, kMaxIntensity);

  const json& fp = rd.required(root, "", "floor_plan");
  rd.expect_object(fp, "/floor_plan", {"wall_height", "wall_thickness", "rooms", "doors"});
  s.plan.wall_height =
      rd.number_or(fp, "/floor_plan", "wall_height", s.plan.wall_height, kMinSize, 100.0);
  s.plan.wall_thickness =
      rd.number_or(fp, "/floor_plan", "wall_thickness", s.plan.wall_thickness, 0.01, 2.0);
  rd.required(fp, "/floor_plan", "rooms");
  parse_list(rd, fp, "/floor_plan", "rooms", s.plan.rooms, parse_room);
  parse_list(rd, fp, "/floor_plan", "doors", s.plan.doors, parse_door);
  parse_list(rd, root, "", "exhibits", s.exhibits, parse_exhibit);
  parse_list(rd, root, "", "lights", s.lights, parse_light);
  parse_list(rd, root, "", "cameras", s.cameras, parse_camera);
  parse_list(rd, root, "", "groups", s.groups, parse_group);
  parse_list(rd, root, "", "people", s.people, parse_person);

  validate_scene(s);
  return s;
}

Scene load_scene(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (st.type() == std::filesystem::file_type::not_found)
    throw SceneError(name, "", "cannot read scene file: no such file");
  if (ec) throw SceneError(name, "", "cannot read scene file: " + ec.message());
  if (!std::filesystem::is_regular_file(st))
    throw SceneError(name, "", "cannot read scene file: not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw SceneError(name, "", "cannot read scene file: " + ec.message());
  if (size > kMaxSceneBytes)
    throw SceneError(name, "",
                     "scene file is " + std::to_string(size) + " bytes; the limit is " +
                         std::to_string(kMaxSceneBytes));
  std::ifstream f(path, std::ios::binary);
  if (!f)
    throw SceneError(name, "", std::string("cannot open scene file: ") + std::strerror(errno));
  std::ostringstream buf;
  buf << f.rdbuf();
  if (f.bad()) throw SceneError(name, "", "cannot read scene file: read error");
  return parse_scene(buf.str(), name);
}

}  // namespace synmov
