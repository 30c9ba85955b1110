// MD3 (Quake III) reader and writer, animation.cfg, and conversion to CharacterModel.
//
// Layout (little-endian, offsets in bytes; see docs/characters.md for the sources):
//   header 108: "IDP3", version 15, name[64], flags, num_frames, num_tags, num_surfaces,
//               num_skins, ofs_frames, ofs_tags, ofs_surfaces, ofs_eof
//   frame 56:   min[3], max[3], local_origin[3], radius, name[16]
//   tag 112:    name[64], origin[3], axis[3][3]          (num_frames * num_tags, frame-major)
//   surface 108: "IDP3", name[64], flags, num_frames, num_shaders, num_verts, num_triangles,
//               ofs_triangles, ofs_shaders, ofs_st, ofs_xyznormal, ofs_end (relative to the
//               surface start; the next surface starts at ofs_end)
//   shader 68:  name[64], index;  triangle 12: int32[3];  st 8: float[2]
//   xyznormal 8: int16 x, y, z (units * 64), uint16 normal: high byte azimuth, low byte
//               zenith, each angle * 2 pi / 256.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "synmov/characters.h"

namespace synmov {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kHeaderSize = 108, kFrameSize = 56, kTagSize = 112, kSurfaceHeaderSize = 108,
                      kShaderSize = 68, kTriangleSize = 12, kStSize = 8, kXyzNormalSize = 8;
constexpr int kMd3Version = 15;
constexpr double kXyzScale = 1.0 / 64.0;  // MD3_XYZ_SCALE: file units per int16 step

/// Bounds-checked little-endian reads inside [0, limit).
class Reader {
 public:
  Reader(std::span<const std::uint8_t> b, std::string_view file) : b_(b), file_(file) {}
  void need(std::int64_t at, std::int64_t size, const std::string& field) const {
    if (at < 0 || size < 0 || at > std::int64_t(b_.size()) || size > std::int64_t(b_.size()) - at)
      fail(field, "lies outside the file (offset " + std::to_string(at) + ", " +
                      std::to_string(size) + " bytes, file " + std::to_string(b_.size()) +
                      " bytes)");
  }
  std::int32_t i32(std::int64_t at, const std::string& field) const {
    need(at, 4, field);
    std::uint32_t v = std::uint32_t(b_[at]) | std::uint32_t(b_[at + 1]) << 8 |
                      std::uint32_t(b_[at + 2]) << 16 | std::uint32_t(b_[at + 3]) << 24;
    std::int32_t r;
    std::memcpy(&r, &v, 4);
    return r;
  }
  std::int16_t i16(std::int64_t at, const std::string& field) const {
    need(at, 2, field);
    const std::uint16_t v = std::uint16_t(b_[at] | (b_[at + 1] << 8));
    std::int16_t r;
    std::memcpy(&r, &v, 2);
    return r;
  }
  std::uint16_t u16(std::int64_t at, const std::string& field) const {
    need(at, 2, field);
    return std::uint16_t(b_[at] | (b_[at + 1] << 8));
  }
  float f32(std::int64_t at, const std::string& field) const {
    const std::int32_t i = i32(at, field);
    float f;
    std::memcpy(&f, &i, 4);
    if (!std::isfinite(f)) fail(field, "is not a finite number");
    return f;
  }
  glm::vec3 vec3(std::int64_t at, const std::string& field) const {
    return {f32(at, field + "/0"), f32(at + 4, field + "/1"), f32(at + 8, field + "/2")};
  }
  /// A name field of `size` bytes: up to the first NUL (a full-length name is accepted).
  std::string name(std::int64_t at, std::size_t size, const std::string& field) const {
    need(at, std::int64_t(size), field);
    std::size_t n = 0;
    while (n < size && b_[at + n] != 0) ++n;
    return std::string(reinterpret_cast<const char*>(b_.data() + at), n);
  }
  std::size_t size() const { return b_.size(); }
  [[noreturn]] void fail(const std::string& field, const std::string& why) const {
    throw SceneError(std::string(file_), field, why);
  }

 private:
  std::span<const std::uint8_t> b_;
  std::string_view file_;
};

void check_count(const Reader& r, std::int32_t v, std::int32_t lo, std::int32_t hi,
                 const std::string& field) {
  if (v < lo || v > hi)
    r.fail(field, std::to_string(v) + " is outside [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "]");
}

glm::vec3 decode_normal(std::uint16_t n) {
  const double azimuth = double((n >> 8) & 0xff) * 2 * kPi / 256;
  const double zenith = double(n & 0xff) * 2 * kPi / 256;
  return glm::vec3(float(det::cos(azimuth) * det::sin(zenith)),
                   float(det::sin(azimuth) * det::sin(zenith)), float(det::cos(zenith)));
}

std::uint16_t encode_normal(glm::vec3 n) {
  const double len = glm::length(glm::dvec3(n));
  if (!(len > 0) || !std::isfinite(len)) return 0;
  const glm::dvec3 u = glm::dvec3(n) / len;
  const double zenith = det::acos(std::clamp(u.z, -1.0, 1.0));
  const double azimuth = det::atan2(u.y, u.x);
  const int zen = int(std::lround(zenith * 256 / (2 * kPi))) & 0xff;
  const int azi = int(std::lround(azimuth * 256 / (2 * kPi))) & 0xff;
  return std::uint16_t((azi << 8) | zen);
}

}  // namespace

Md3Model parse_md3(std::span<const std::uint8_t> bytes, std::string_view file) {
  const Reader r(bytes, file);
  if (bytes.size() < kHeaderSize)
    r.fail("/header", "file is " + std::to_string(bytes.size()) + " bytes, shorter than the " +
                          std::to_string(kHeaderSize) + "-byte header");
  if (std::memcmp(bytes.data(), "IDP3", 4) != 0) r.fail("/header/ident", "magic is not \"IDP3\"");
  const std::int32_t version = r.i32(4, "/header/version");
  if (version != kMd3Version)
    r.fail("/header/version", "version " + std::to_string(version) + " is not 15");
  Md3Model m;
  m.name = r.name(8, 64, "/header/name");
  const std::int32_t num_frames = r.i32(76, "/header/num_frames");
  const std::int32_t num_tags = r.i32(80, "/header/num_tags");
  const std::int32_t num_surfaces = r.i32(84, "/header/num_surfaces");
  const std::int32_t num_skins = r.i32(88, "/header/num_skins");
  const std::int32_t ofs_frames = r.i32(92, "/header/ofs_frames");
  const std::int32_t ofs_tags = r.i32(96, "/header/ofs_tags");
  const std::int32_t ofs_surfaces = r.i32(100, "/header/ofs_surfaces");
  const std::int32_t ofs_eof = r.i32(104, "/header/ofs_eof");
  check_count(r, num_frames, 1, kMd3MaxFrames, "/header/num_frames");
  check_count(r, num_tags, 0, kMd3MaxTags, "/header/num_tags");
  check_count(r, num_surfaces, 0, kMd3MaxSurfaces, "/header/num_surfaces");
  check_count(r, num_skins, 0, kMd3MaxShaders, "/header/num_skins");
  if (ofs_eof < std::int32_t(kHeaderSize) || std::size_t(ofs_eof) > bytes.size())
    r.fail("/header/ofs_eof", std::to_string(ofs_eof) + " is not within the file (" +
                                  std::to_string(bytes.size()) + " bytes)");
  // Everything must lie in [0, ofs_eof).
  const Reader in(bytes.first(std::size_t(ofs_eof)), file);
  auto need_block = [&](std::int64_t at, std::int64_t count, std::size_t size,
                        const std::string& field) {
    if (at < std::int64_t(kHeaderSize) && count > 0)
      in.fail(field, "offset " + std::to_string(at) + " points into the header");
    in.need(at, count * std::int64_t(size), field);
  };

  need_block(ofs_frames, num_frames, kFrameSize, "/header/ofs_frames");
  for (int f = 0; f < num_frames; ++f) {
    const std::int64_t at = ofs_frames + std::int64_t(f) * kFrameSize;
    const std::string w = "/frames/" + std::to_string(f);
    Md3Frame fr;
    fr.min_bounds = in.vec3(at, w + "/min_bounds");
    fr.max_bounds = in.vec3(at + 12, w + "/max_bounds");
    fr.local_origin = in.vec3(at + 24, w + "/local_origin");
    fr.radius = in.f32(at + 36, w + "/radius");
    fr.name = in.name(at + 40, 16, w + "/name");
    m.frames.push_back(fr);
  }

  need_block(ofs_tags, std::int64_t(num_frames) * num_tags, kTagSize, "/header/ofs_tags");
  for (int f = 0; f < num_frames; ++f)
    for (int t = 0; t < num_tags; ++t) {
      const std::int64_t at = ofs_tags + (std::int64_t(f) * num_tags + t) * kTagSize;
      const std::string w = "/tags/" + std::to_string(f * num_tags + t);
      Md3Tag tag;
      tag.name = in.name(at, 64, w + "/name");
      if (tag.name.empty()) in.fail(w + "/name", "tag name is empty");
      if (f == 0) {
        if (std::find(m.tag_names.begin(), m.tag_names.end(), tag.name) != m.tag_names.end())
          in.fail(w + "/name", "tag \"" + tag.name + "\" appears twice");
        m.tag_names.push_back(tag.name);
      } else if (tag.name != m.tag_names[std::size_t(t)]) {
        in.fail(w + "/name", "tag \"" + tag.name + "\" in frame " + std::to_string(f) +
                                 " differs from \"" + m.tag_names[std::size_t(t)] +
                                 "\" in frame 0");
      }
      tag.origin = in.vec3(at + 64, w + "/origin");
      for (int k = 0; k < 3; ++k)
        tag.axes[k] = in.vec3(at + 76 + 12 * k, w + "/axis/" + std::to_string(k));
      // Tag axes must be a rotation: orthonormal within this tolerance, determinant +1.
      constexpr float kAxisTolerance = 1e-2f;
      const glm::mat3 g = glm::transpose(tag.axes) * tag.axes;
      bool ortho = std::fabs(glm::determinant(tag.axes) - 1.0f) < kAxisTolerance;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          ortho = ortho && std::fabs(g[i][j] - (i == j ? 1.0f : 0.0f)) < kAxisTolerance;
      if (!ortho) in.fail(w + "/axis", "tag axes are not a rotation");
      m.tags.push_back(tag);
    }

  std::int64_t at = ofs_surfaces;
  for (int s = 0; s < num_surfaces; ++s) {
    const std::string w = "/surfaces/" + std::to_string(s);
    if (at < std::int64_t(kHeaderSize)) in.fail(w, "surface offset points into the header");
    in.need(at, kSurfaceHeaderSize, w + "/header");
    if (std::memcmp(bytes.data() + at, "IDP3", 4) != 0)
      in.fail(w + "/ident", "magic is not \"IDP3\"");
    Md3Surface sf;
    sf.name = in.name(at + 4, 64, w + "/name");
    const std::int32_t s_frames = in.i32(at + 72, w + "/num_frames");
    const std::int32_t s_shaders = in.i32(at + 76, w + "/num_shaders");
    const std::int32_t s_verts = in.i32(at + 80, w + "/num_verts");
    const std::int32_t s_tris = in.i32(at + 84, w + "/num_triangles");
    const std::int32_t o_tris = in.i32(at + 88, w + "/ofs_triangles");
    const std::int32_t o_shaders = in.i32(at + 92, w + "/ofs_shaders");
    const std::int32_t o_st = in.i32(at + 96, w + "/ofs_st");
    const std::int32_t o_xyz = in.i32(at + 100, w + "/ofs_xyznormal");
    const std::int32_t o_end = in.i32(at + 104, w + "/ofs_end");
    if (s_frames != num_frames)
      in.fail(w + "/num_frames",
              std::to_string(s_frames) + " differs from the model's " + std::to_string(num_frames));
    check_count(in, s_shaders, 0, kMd3MaxShaders, w + "/num_shaders");
    check_count(in, s_verts, 0, kMd3MaxVertices, w + "/num_verts");
    check_count(in, s_tris, 0, kMd3MaxTriangles, w + "/num_triangles");
    if (o_end < std::int32_t(kSurfaceHeaderSize))
      in.fail(w + "/ofs_end", std::to_string(o_end) + " is inside the surface header");
    in.need(at, o_end, w + "/ofs_end");
    const Reader sr(bytes.subspan(std::size_t(at), std::size_t(o_end)), file);
    auto need_in_surface = [&](std::int32_t ofs, std::int64_t count, std::size_t size,
                               const std::string& field) {
      if (count == 0) return;
      if (ofs < std::int32_t(kSurfaceHeaderSize))
        sr.fail(field, "offset " + std::to_string(ofs) + " points into the surface header");
      sr.need(ofs, count * std::int64_t(size), field + " (past ofs_end)");
    };
    need_in_surface(o_shaders, s_shaders, kShaderSize, w + "/ofs_shaders");
    need_in_surface(o_tris, s_tris, kTriangleSize, w + "/ofs_triangles");
    need_in_surface(o_st, s_verts, kStSize, w + "/ofs_st");
    need_in_surface(o_xyz, std::int64_t(s_verts) * s_frames, kXyzNormalSize, w + "/ofs_xyznormal");
    for (int k = 0; k < s_shaders; ++k)
      sf.shaders.push_back(sr.name(o_shaders + std::int64_t(k) * kShaderSize, 64,
                                   w + "/shaders/" + std::to_string(k) + "/name"));
    for (int t = 0; t < s_tris; ++t) {
      std::array<std::int32_t, 3> tri{};
      for (int k = 0; k < 3; ++k) {
        const std::string f = w + "/triangles/" + std::to_string(t) + "/" + std::to_string(k);
        tri[k] = sr.i32(o_tris + std::int64_t(t) * kTriangleSize + 4 * k, f);
        if (tri[k] < 0 || tri[k] >= s_verts)
          sr.fail(f, "vertex index " + std::to_string(tri[k]) + " is outside [0, " +
                         std::to_string(s_verts) + ")");
      }
      sf.triangles.push_back(tri);
    }
    for (int v = 0; v < s_verts; ++v) {
      const std::string f = w + "/st/" + std::to_string(v);
      sf.st.push_back({sr.f32(o_st + std::int64_t(v) * kStSize, f + "/0"),
                       sr.f32(o_st + std::int64_t(v) * kStSize + 4, f + "/1")});
    }
    sf.frame_count = s_frames;
    sf.vertex_count = s_verts;
    sf.positions.reserve(std::size_t(s_verts) * s_frames);
    sf.normals.reserve(std::size_t(s_verts) * s_frames);
    for (std::int64_t v = 0; v < std::int64_t(s_verts) * s_frames; ++v) {
      const std::int64_t p = o_xyz + v * kXyzNormalSize;
      const std::string f = w + "/xyznormal";
      sf.positions.push_back(glm::vec3(float(sr.i16(p, f) * kXyzScale),
                                       float(sr.i16(p + 2, f) * kXyzScale),
                                       float(sr.i16(p + 4, f) * kXyzScale)));
      sf.normals.push_back(decode_normal(sr.u16(p + 6, f)));
    }
    m.surfaces.push_back(std::move(sf));
    at += o_end;
  }
  return m;
}

namespace {

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw SceneError(path.string(), "", "cannot open the file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)),
                                  std::istreambuf_iterator<char>());
  if (f.bad()) throw SceneError(path.string(), "", "cannot read the file");
  return bytes;
}

class Writer {
 public:
  void i32(std::int32_t v) {
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    for (int k = 0; k < 4; ++k) b.push_back(std::uint8_t(u >> (8 * k)));
  }
  void i16(std::int16_t v) {
    std::uint16_t u;
    std::memcpy(&u, &v, 2);
    b.push_back(std::uint8_t(u));
    b.push_back(std::uint8_t(u >> 8));
  }
  void f32(float f) {
    std::int32_t i;
    std::memcpy(&i, &f, 4);
    i32(i);
  }
  void vec3(glm::vec3 v) {
    f32(v.x);
    f32(v.y);
    f32(v.z);
  }
  void name(const std::string& s, std::size_t size) {
    if (s.size() >= size) throw Error("write_md3: name \"" + s + "\" is too long");
    b.insert(b.end(), s.begin(), s.end());
    b.insert(b.end(), size - s.size(), 0);
  }
  void put_i32(std::size_t at, std::int32_t v) {
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    for (int k = 0; k < 4; ++k) b[at + k] = std::uint8_t(u >> (8 * k));
  }
  std::vector<std::uint8_t> b;
};

std::int16_t to_fixed(float v, const std::string& what) {
  const double q = std::round(double(v) / kXyzScale);
  if (!std::isfinite(q) || q < -32768 || q > 32767)
    throw Error("write_md3: " + what + " (" + std::to_string(v) + ") does not fit int16 / 64");
  return std::int16_t(q);
}

}  // namespace

Md3Model load_md3(const std::filesystem::path& path) {
  const auto bytes = read_bytes(path);
  return parse_md3(bytes, path.string());
}

std::vector<std::uint8_t> write_md3(const Md3Model& m) {
  const int nf = int(m.frames.size());
  const int nt = int(m.tag_names.size());
  if (nf < 1 || nf > kMd3MaxFrames) throw Error("write_md3: frame count out of range");
  if (nt > kMd3MaxTags || m.tags.size() != std::size_t(nf) * nt)
    throw Error("write_md3: tags do not match tag names times frames");
  if (m.surfaces.size() > std::size_t(kMd3MaxSurfaces)) throw Error("write_md3: too many surfaces");
  Writer w;
  w.b.insert(w.b.end(), {'I', 'D', 'P', '3'});
  w.i32(kMd3Version);
  w.name(m.name, 64);
  w.i32(0);  // flags
  w.i32(nf);
  w.i32(nt);
  w.i32(int(m.surfaces.size()));
  w.i32(0);  // skins
  const std::size_t ofs_fields = w.b.size();
  for (int k = 0; k < 4; ++k) w.i32(0);  // patched below
  const std::size_t ofs_frames = w.b.size();
  for (const Md3Frame& f : m.frames) {
    w.vec3(f.min_bounds);
    w.vec3(f.max_bounds);
    w.vec3(f.local_origin);
    w.f32(f.radius);
    w.name(f.name, 16);
  }
  const std::size_t ofs_tags = w.b.size();
  for (std::size_t i = 0; i < m.tags.size(); ++i) {
    w.name(m.tag_names[i % std::size_t(nt)], 64);
    w.vec3(m.tags[i].origin);
    for (int k = 0; k < 3; ++k) w.vec3(m.tags[i].axes[k]);
  }
  const std::size_t ofs_surfaces = w.b.size();
  for (const Md3Surface& s : m.surfaces) {
    if (s.frame_count != nf || s.positions.size() != std::size_t(s.vertex_count) * nf ||
        s.normals.size() != s.positions.size() || s.st.size() != std::size_t(s.vertex_count))
      throw Error("write_md3: surface \"" + s.name + "\" arrays do not match its counts");
    if (s.vertex_count > kMd3MaxVertices || s.triangles.size() > std::size_t(kMd3MaxTriangles) ||
        s.shaders.size() > std::size_t(kMd3MaxShaders))
      throw Error("write_md3: surface \"" + s.name + "\" exceeds the MD3 limits");
    const std::size_t start = w.b.size();
    w.b.insert(w.b.end(), {'I', 'D', 'P', '3'});
    w.name(s.name, 64);
    w.i32(0);
    w.i32(nf);
    w.i32(int(s.shaders.size()));
    w.i32(s.vertex_count);
    w.i32(int(s.triangles.size()));
    const std::int32_t o_shaders = std::int32_t(kSurfaceHeaderSize);
    const std::int32_t o_tris = o_shaders + std::int32_t(s.shaders.size() * kShaderSize);
    const std::int32_t o_st = o_tris + std::int32_t(s.triangles.size() * kTriangleSize);
    const std::int32_t o_xyz = o_st + std::int32_t(std::size_t(s.vertex_count) * kStSize);
    const std::int32_t o_end =
        o_xyz + std::int32_t(std::size_t(s.vertex_count) * nf * kXyzNormalSize);
    w.i32(o_tris);
    w.i32(o_shaders);
    w.i32(o_st);
    w.i32(o_xyz);
    w.i32(o_end);
    for (std::size_t k = 0; k < s.shaders.size(); ++k) {
      w.name(s.shaders[k], 64);
      w.i32(std::int32_t(k));
    }
    for (const auto& t : s.triangles) {
      for (int k = 0; k < 3; ++k) {
        if (t[k] < 0 || t[k] >= s.vertex_count)
          throw Error("write_md3: surface \"" + s.name + "\" has a vertex index out of range");
        w.i32(t[k]);
      }
    }
    for (const glm::vec2& st : s.st) {
      w.f32(st.x);
      w.f32(st.y);
    }
    for (std::size_t v = 0; v < s.positions.size(); ++v) {
      w.i16(to_fixed(s.positions[v].x, s.name + " x"));
      w.i16(to_fixed(s.positions[v].y, s.name + " y"));
      w.i16(to_fixed(s.positions[v].z, s.name + " z"));
      const std::uint16_t n = encode_normal(s.normals[v]);
      w.i16(std::int16_t(n));
    }
    SYNMOV_INVARIANT(w.b.size() - start == std::size_t(o_end), "md3_surface_size");
  }
  w.put_i32(ofs_fields, std::int32_t(ofs_frames));
  w.put_i32(ofs_fields + 4, std::int32_t(ofs_tags));
  w.put_i32(ofs_fields + 8, std::int32_t(ofs_surfaces));
  w.put_i32(ofs_fields + 12, std::int32_t(w.b.size()));
  return std::move(w.b);
}

// ---------------------------------------------------------------------------------------------
// animation.cfg

namespace {
constexpr std::string_view kAnimNames[kMd3AnimationCount] = {
    "BOTH_DEATH1", "BOTH_DEAD1",    "BOTH_DEATH2",  "BOTH_DEAD2",    "BOTH_DEATH3",
    "BOTH_DEAD3",  "TORSO_GESTURE", "TORSO_ATTACK", "TORSO_ATTACK2", "TORSO_DROP",
    "TORSO_RAISE", "TORSO_STAND",   "TORSO_STAND2", "LEGS_WALKCR",   "LEGS_WALK",
    "LEGS_RUN",    "LEGS_BACK",     "LEGS_SWIM",    "LEGS_JUMP",     "LEGS_LAND",
    "LEGS_JUMPB",  "LEGS_LANDB",    "LEGS_IDLE",    "LEGS_IDLECR",   "LEGS_TURN"};
enum : int {
  kTorsoGesture = 6,
  kTorsoStand = 11,
  kLegsWalkCr = 13,
  kLegsWalk = 14,
  kLegsRun = 15,
  kLegsBack = 16,
  kLegsIdle = 22
};
/// Quake III Team Arena adds up to six more animations (TORSO_GETFLAG ...); they are read and
/// ignored.
constexpr int kMaxCfgAnimations = 31;

std::vector<std::string> tokens(std::string_view line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size()) break;
    if (line.substr(i, 2) == "//") break;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    out.emplace_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool parse_int(const std::string& s, int& v) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}
bool parse_double(const std::string& s, double& v) {
  // from_chars for double is in libstdc++ 11+; locale independent.
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
}
}  // namespace

std::string_view md3_animation_name(int index) {
  return index >= 0 && index < kMd3AnimationCount ? kAnimNames[index] : std::string_view("?");
}

Md3AnimationConfig parse_animation_cfg(std::string_view text, std::string_view name) {
  Md3AnimationConfig cfg;
  int count = 0, line_no = 0;
  std::size_t pos = 0;
  const std::string file(name);
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::string where = "line " + std::to_string(line_no);
    const auto t = tokens(line);
    if (t.empty()) continue;
    auto fail = [&](const std::string& why) { throw SceneError(file, where, why); };
    if (t[0] == "sex") {
      if (t.size() != 2) fail("\"sex\" takes one value");
      cfg.sex = t[1];
    } else if (t[0] == "footsteps") {
      if (t.size() != 2) fail("\"footsteps\" takes one value");
      cfg.footsteps = t[1];
    } else if (t[0] == "headoffset") {
      if (t.size() != 4) fail("\"headoffset\" takes three numbers");
      for (int k = 0; k < 3; ++k) {
        double v;
        if (!parse_double(t[std::size_t(k) + 1], v)) fail("headoffset value is not a number");
        cfg.head_offset[k] = float(v);
      }
    } else if (t[0] == "fixedlegs" || t[0] == "fixedtorso") {
      // Team Arena flags: no effect here.
    } else {
      if (t.size() != 4)
        fail("expected \"first count looping fps\", got " + std::to_string(t.size()) + " values");
      int first, n, loop;
      double fps;
      if (!parse_int(t[0], first) || !parse_int(t[1], n) || !parse_int(t[2], loop))
        fail("first, count and looping must be integers");
      if (!parse_double(t[3], fps)) fail("fps is not a finite number");
      if (first < 0 || first >= kMd3MaxFrames) fail("first frame is outside [0, 1024)");
      if (n < 0 || n > kMd3MaxFrames) fail("frame count is outside [0, 1024]");
      if (loop < 0 || loop > n) fail("looping frames must be within [0, count]");
      if (!(fps > 0) || fps > 1000) fail("fps must be in (0, 1000]");
      if (count >= kMaxCfgAnimations) fail("more than 31 animations");
      if (count < kMd3AnimationCount) cfg.animations[std::size_t(count)] = {first, n, loop, fps};
      ++count;
    }
  }
  if (count < kMd3AnimationCount)
    throw SceneError(file, "",
                     "only " + std::to_string(count) + " animations, " +
                         std::string(kAnimNames[count]) + " and later are missing");
  return cfg;
}

std::string write_animation_cfg(const Md3AnimationConfig& cfg) {
  std::ostringstream o;
  o.imbue(std::locale::classic());
  o << "// animation.cfg written by synmov\n";
  if (!cfg.sex.empty()) o << "sex " << cfg.sex << "\n";
  if (!cfg.footsteps.empty()) o << "footsteps " << cfg.footsteps << "\n";
  o << "headoffset " << cfg.head_offset.x << " " << cfg.head_offset.y << " " << cfg.head_offset.z
    << "\n";
  char buf[128];
  for (int i = 0; i < kMd3AnimationCount; ++i) {
    const Md3Animation& a = cfg.animations[std::size_t(i)];
    const auto r = std::to_chars(buf, buf + sizeof buf, a.fps);
    o << a.first << "\t" << a.count << "\t" << a.looping << "\t" << std::string(buf, r.ptr)
      << "\t// " << kAnimNames[i] << "\n";
  }
  return o.str();
}

// ---------------------------------------------------------------------------------------------
// Conversion

namespace {

Part part_from_md3(const Md3Model& md3, double mpu, int material_base, Md3ImportReport* report,
                   const std::string& part_name) {
  Part p;
  p.name = part_name;
  p.frame_count = int(md3.frames.size());
  p.tag_names = md3.tag_names;
  for (const Md3Tag& t : md3.tags) {
    TagFrame tf;
    tf.origin = glm::vec3(glm::dvec3(t.origin) * mpu);
    tf.rotation = glm::normalize(glm::quat_cast(t.axes));
    p.tags.push_back(tf);
  }
  for (std::size_t si = 0; si < md3.surfaces.size(); ++si) {
    const Md3Surface& ms = md3.surfaces[si];
    Surface s;
    s.name = ms.name;
    s.material = material_base;
    s.vertex_count = std::size_t(ms.vertex_count);
    // Quake III winds triangles clockwise seen from outside; synmov counter-clockwise.
    for (const auto& t : ms.triangles)
      s.indices.insert(s.indices.end(),
                       {std::uint32_t(t[0]), std::uint32_t(t[2]), std::uint32_t(t[1])});
    s.uvs = ms.st;
    s.positions.reserve(ms.positions.size());
    for (const glm::vec3& v : ms.positions) s.positions.push_back(glm::vec3(glm::dvec3(v) * mpu));
    s.normals = ms.normals;
    if (report) {
      MeshCheckOptions o;
      o.weld_equal_positions = true;
      const MeshCheckReport r =
          check_mesh(std::span<const glm::vec3>(s.positions.data(), s.vertex_count), s.indices, o);
      report->lines.push_back(part_name + "/" + s.name + ": " + r.summary());
      report->all_closed = report->all_closed && r.closed();
    }
    p.surfaces.push_back(std::move(s));
  }
  return p;
}

}  // namespace

CharacterModel import_md3_character(const Md3Model& lower, const Md3Model& upper,
                                    const Md3Model& head, const Md3AnimationConfig& cfg,
                                    const Md3ImportOptions& opt, Md3ImportReport* report) {
  if (!(opt.metres_per_unit > 0) || !std::isfinite(opt.metres_per_unit))
    throw Error("Md3ImportOptions: metres_per_unit must be finite and > 0.");
  if (report) {
    report->lines.clear();
    report->all_closed = true;
  }
  const double mpu = opt.metres_per_unit;
  CharacterModel m;
  m.name = lower.name + "+" + upper.name + "+" + head.name;
  // One grey-ish material per part (MD3 shaders name textures, which synmov does not load).
  m.materials = {Material{glm::vec3(0.25f, 0.25f, 0.35f)}, Material{glm::vec3(0.55f, 0.2f, 0.15f)},
                 Material{glm::vec3(0.7f, 0.55f, 0.45f)}};
  m.legs = part_from_md3(lower, mpu, 0, report, "legs");
  m.torso = part_from_md3(upper, mpu, 1, report, "torso");
  m.head = part_from_md3(head, mpu, 2, report, "head");
  m.tag_torso = m.legs.find_tag("tag_torso");
  if (m.tag_torso < 0) throw SceneError(lower.name, "/tags", "lower model has no tag_torso");
  m.tag_head = m.torso.find_tag("tag_head");
  if (m.tag_head < 0) throw SceneError(upper.name, "/tags", "upper model has no tag_head");

  // Legs frame numbers in animation.cfg count the torso-only frames too (Quake III subtracts
  // the gap between LEGS_WALKCR and TORSO_GESTURE).
  const int skip = cfg.animations[kLegsWalkCr].first - cfg.animations[kTorsoGesture].first;
  auto legs_range = [&](int a) {
    const Md3Animation& an = cfg.animations[std::size_t(a)];
    FrameRange r{an.first - skip, std::max(1, an.count), 0.0};
    if (r.first < 0 || r.first + r.count > m.legs.frame_count)
      throw SceneError(lower.name, "/animation.cfg/" + std::string(kAnimNames[a]),
                       "frames " + std::to_string(r.first) + ".." +
                           std::to_string(r.first + r.count - 1) + " are outside the " +
                           std::to_string(m.legs.frame_count) + " frames of the lower model");
    return r;
  };
  const Md3Animation& stand = cfg.animations[kTorsoStand];
  FrameRange torso{stand.first, std::max(1, stand.count), std::max(1, stand.count) / stand.fps};
  if (torso.first < 0 || torso.first + torso.count > m.torso.frame_count)
    throw SceneError(
        upper.name, "/animation.cfg/TORSO_STAND",
        "frames outside the " + std::to_string(m.torso.frame_count) + " frames of the upper model");
  auto cycle = [&](int a, double speed_units) {
    const Md3Animation& an = cfg.animations[std::size_t(a)];
    return std::max(1, an.count) / an.fps * speed_units * mpu;
  };
  auto set = [&](AnimClass c, int anim, double speed_units, double motion_yaw) {
    ClassAnimation& ca = m.classes[int(c)];
    ca.legs = legs_range(anim);
    ca.torso = torso;
    ca.cycle_distance = speed_units > 0 ? cycle(anim, speed_units) : 0.0;
    const Md3Animation& an = cfg.animations[std::size_t(anim)];
    ca.idle_period = std::max(1, an.count) / an.fps;
    ca.motion_yaw = motion_yaw;
  };
  set(AnimClass::Idle, kLegsIdle, 0.0, 0.0);
  set(AnimClass::Walk, kLegsWalk, opt.walk_speed_units, 0.0);
  set(AnimClass::Run, kLegsRun, opt.run_speed_units, 0.0);
  set(AnimClass::WalkBack, kLegsBack, opt.back_speed_units, kPi);
  // No sideways animations in Quake III: walk frames, legs turned to the travel direction.
  set(AnimClass::StrideLeft, kLegsWalk, opt.walk_speed_units, 0.0);
  set(AnimClass::StrideRight, kLegsWalk, opt.walk_speed_units, 0.0);

  // Quake III puts the lower model's origin at the hips; synmov on the floor: lift the legs so
  // the lowest vertex of the idle frames is at z = 0.
  float min_z = std::numeric_limits<float>::infinity();
  const FrameRange idle = m.classes[int(AnimClass::Idle)].legs;
  for (const Surface& s : m.legs.surfaces)
    for (int f = idle.first; f < idle.first + idle.count; ++f)
      for (std::size_t v = 0; v < s.vertex_count; ++v)
        min_z = std::min(min_z, s.positions[std::size_t(f) * s.vertex_count + v].z);
  if (!std::isfinite(min_z)) min_z = 0.0f;
  for (Surface& s : m.legs.surfaces)
    for (glm::vec3& p : s.positions) p.z -= min_z;
  for (TagFrame& t : m.legs.tags) t.origin.z -= min_z;
  // Standing height: top of the idle head over the floor.
  float top = 0;
  for (const Surface& s : m.head.surfaces)
    for (std::size_t v = 0; v < s.vertex_count; ++v) top = std::max(top, s.positions[v].z);
  m.height =
      double(
          m.legs.tags[std::size_t(idle.first) * m.legs.tag_names.size() + m.tag_torso].origin.z) +
      double(
          m.torso.tags[std::size_t(torso.first) * m.torso.tag_names.size() + m.tag_head].origin.z) +
      double(top);
  validate_model(m);
  return m;
}

CharacterModel load_md3_character(const std::filesystem::path& folder,
                                  const Md3ImportOptions& options, Md3ImportReport* report) {
  const Md3Model lower = load_md3(folder / "lower.md3");
  const Md3Model upper = load_md3(folder / "upper.md3");
  const Md3Model head = load_md3(folder / "head.md3");
  const auto cfg_path = folder / "animation.cfg";
  const auto bytes = read_bytes(cfg_path);
  const Md3AnimationConfig cfg = parse_animation_cfg(
      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
      cfg_path.string());
  return import_md3_character(lower, upper, head, cfg, options, report);
}

Md3Model export_md3_part(const CharacterModel& model, int part_index, double mpu) {
  if (part_index < 0 || part_index > 2) throw Error("export_md3_part: part must be 0, 1 or 2.");
  if (!(mpu > 0)) throw Error("export_md3_part: metres_per_unit must be > 0.");
  const Part& p = part_index == 0 ? model.legs : part_index == 1 ? model.torso : model.head;
  Md3Model m;
  m.name = p.name;
  m.tag_names = p.tag_names;
  for (const TagFrame& t : p.tags) {
    Md3Tag tag;
    tag.origin = glm::vec3(glm::dvec3(t.origin) / mpu);
    tag.axes = glm::mat3_cast(t.rotation);
    m.tags.push_back(tag);
  }
  for (std::size_t i = 0; i < m.tags.size(); ++i)
    m.tags[i].name = p.tag_names[i % p.tag_names.size()];
  for (int f = 0; f < p.frame_count; ++f) {
    Md3Frame fr;
    fr.name = "frame" + std::to_string(f);
    glm::vec3 lo(std::numeric_limits<float>::infinity()),
        hi(-std::numeric_limits<float>::infinity());
    for (const Surface& s : p.surfaces)
      for (std::size_t v = 0; v < s.vertex_count; ++v) {
        const glm::vec3 q =
            glm::vec3(glm::dvec3(s.positions[std::size_t(f) * s.vertex_count + v]) / mpu);
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
      }
    if (!std::isfinite(lo.x)) lo = hi = glm::vec3(0.0f);
    fr.min_bounds = lo;
    fr.max_bounds = hi;
    fr.radius = std::max(glm::length(lo), glm::length(hi));
    m.frames.push_back(fr);
  }
  for (const Surface& s : p.surfaces) {
    Md3Surface ms;
    ms.name = s.name;
    ms.shaders = {"synmov/" + s.name};
    ms.frame_count = p.frame_count;
    ms.vertex_count = int(s.vertex_count);
    for (std::size_t t = 0; t + 2 < s.indices.size(); t += 3)  // back to clockwise
      ms.triangles.push_back({std::int32_t(s.indices[t]), std::int32_t(s.indices[t + 2]),
                              std::int32_t(s.indices[t + 1])});
    ms.st = s.uvs.empty() ? std::vector<glm::vec2>(s.vertex_count, glm::vec2(0.0f)) : s.uvs;
    for (const glm::vec3& v : s.positions) ms.positions.push_back(glm::vec3(glm::dvec3(v) / mpu));
    ms.normals = s.normals;
    m.surfaces.push_back(std::move(ms));
  }
  return m;
}

void write_md3_character(const CharacterModel& model, const std::filesystem::path& folder,
                         const Md3ImportOptions& opt) {
  validate_model(model);
  const double mpu = opt.metres_per_unit;
  Md3Model lower = export_md3_part(model, 0, mpu);
  // Quake III's lower origin is at the hips: move down by the first tag_torso height.
  const float drop = lower.tags[std::size_t(model.tag_torso)].origin.z;
  for (Md3Surface& s : lower.surfaces)
    for (glm::vec3& p : s.positions) p.z -= drop;
  for (Md3Tag& t : lower.tags) t.origin.z -= drop;
  for (Md3Frame& f : lower.frames) {
    f.min_bounds.z -= drop;
    f.max_bounds.z -= drop;
  }
  lower.name = "lower";
  Md3Model upper = export_md3_part(model, 1, mpu);
  upper.name = "upper";
  Md3Model head = export_md3_part(model, 2, mpu);
  head.name = "head";

  Md3AnimationConfig cfg;
  cfg.sex = "m";
  cfg.footsteps = "normal";
  // Legs frame numbers written with skip = 0 (LEGS_WALKCR starts where TORSO_GESTURE does).
  const ClassAnimation& idle = model.classes[int(AnimClass::Idle)];
  for (int i = 0; i < kMd3AnimationCount; ++i) cfg.animations[std::size_t(i)] = {0, 1, 0, 1.0};
  const double idle_fps = idle.torso.count / idle.idle_period;
  cfg.animations[kTorsoStand] = {idle.torso.first, idle.torso.count, idle.torso.count, idle_fps};
  cfg.animations[kTorsoGesture] = {0, 1, 0, 1.0};
  cfg.animations[kLegsWalkCr] = {0, 1, 0, 1.0};
  auto legs = [&](int anim, AnimClass c, double speed_units) {
    const ClassAnimation& ca = model.classes[int(c)];
    const double fps = speed_units > 0 ? ca.legs.count * speed_units * mpu / ca.cycle_distance
                                       : ca.legs.count / ca.idle_period;
    cfg.animations[std::size_t(anim)] = {ca.legs.first, ca.legs.count, ca.legs.count, fps};
  };
  legs(kLegsIdle, AnimClass::Idle, 0.0);
  legs(kLegsWalk, AnimClass::Walk, opt.walk_speed_units);
  legs(kLegsRun, AnimClass::Run, opt.run_speed_units);
  legs(kLegsBack, AnimClass::WalkBack, opt.back_speed_units);

  std::filesystem::create_directories(folder);
  auto put = [&](const char* file, const std::vector<std::uint8_t>& bytes) {
    write_file_atomic(folder / file,
                      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  };
  put("lower.md3", write_md3(lower));
  put("upper.md3", write_md3(upper));
  put("head.md3", write_md3(head));
  write_file_atomic(folder / "animation.cfg", write_animation_cfg(cfg));
}

}  // namespace synmov
