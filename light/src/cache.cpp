// The bake's file cache: <dir>/lightmap-<key>.bin holds the chart texels only; the chart layout
// (meshes, lightmap coordinates) is rebuilt from the input, which is cheap and deterministic,
// and must give the same chart sizes as the file or the file is not used.
//
// File (little-endian, as x86-64 writes it): "SYNMOVLM", u32 format version, u32 0, the key
// (64 hex characters), u64 chart count, per chart u32 width, u32 height, u16 any_visible,
// u16 0, width*height u16 visible, width*height*3 f32 indirect; then the sha256 (64 hex
// characters) of everything before it.
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "light_internal.h"
#include "synmov/base/image.h"

namespace synmov {

namespace {

constexpr char kMagic[8] = {'S', 'Y', 'N', 'M', 'O', 'V', 'L', 'M'};
constexpr std::size_t kHexLen = 64;

template <class T>
void put(std::vector<std::uint8_t>& b, const T& v) {
  // resize + memcpy rather than insert: g++ 12 warns (-Wstringop-overflow) on a range insert
  // of a few bytes into a vector it cannot size.
  const std::size_t at = b.size();
  b.resize(at + sizeof(T));
  std::memcpy(b.data() + at, &v, sizeof(T));
}
template <class T>
void put_span(std::vector<std::uint8_t>& b, const T* v, std::size_t n) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(v);
  b.insert(b.end(), p, p + n * sizeof(T));
}
void put_str(std::vector<std::uint8_t>& b, std::string_view s) {
  put(b, std::uint64_t(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}

struct Reader {
  const std::vector<std::uint8_t>& b;
  std::size_t at = 0;
  template <class T>
  bool get(T& v) {
    if (b.size() - at < sizeof(T)) return false;
    std::memcpy(&v, b.data() + at, sizeof(T));
    at += sizeof(T);
    return true;
  }
  template <class T>
  bool get_span(T* v, std::size_t n) {
    if (n > (b.size() - at) / sizeof(T)) return false;
    std::memcpy(v, b.data() + at, n * sizeof(T));
    at += n * sizeof(T);
    return true;
  }
};

// Reads the file into the layout's charts; returns "" on success, else why not.
std::string read_cache(const std::filesystem::path& file, const std::string& key,
                       StaticGeometry& g) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return "no cache file";
  std::vector<std::uint8_t> b((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
  if (in.bad()) return "cache file could not be read";
  if (b.size() < sizeof(kMagic) + 8 + kHexLen + 8 + kHexLen) return "cache file truncated";
  const std::size_t body = b.size() - kHexLen;
  const std::string sum(b.begin() + std::ptrdiff_t(body), b.end());
  if (sha256_hex(std::span<const std::uint8_t>(b.data(), body)) != sum)
    return "cache file checksum mismatch (truncated or corrupt)";
  Reader r{b};
  char magic[8];
  std::uint32_t version = 0, zero = 0;
  if (!r.get_span(magic, 8) || std::memcmp(magic, kMagic, 8) != 0)
    return "not a lightmap cache file";
  if (!r.get(version) || version != kBakeFormatVersion || !r.get(zero))
    return "cache file has another format version";
  std::string k(kHexLen, '\0');
  if (!r.get_span(k.data(), kHexLen) || k != key) return "cache file is for another key";
  std::uint64_t n = 0;
  if (!r.get(n) || n != g.charts.size()) return "cache file has another chart count";
  std::vector<LightmapChart> charts(g.charts.size());
  for (std::size_t c = 0; c < charts.size(); ++c) {
    std::uint32_t w = 0, h = 0;
    std::uint16_t any = 0, pad = 0;
    if (!r.get(w) || !r.get(h) || !r.get(any) || !r.get(pad)) return "cache file truncated";
    if (int(w) != g.charts[c].width || int(h) != g.charts[c].height)
      return "cache file has another chart size";
    LightmapChart& ch = charts[c];
    ch.width = int(w);
    ch.height = int(h);
    ch.any_visible = any;
    ch.visible.resize(std::size_t(w) * h);
    ch.indirect.resize(std::size_t(w) * h);
    if (!r.get_span(ch.visible.data(), ch.visible.size()) ||
        !r.get_span(reinterpret_cast<float*>(ch.indirect.data()), 3 * ch.indirect.size()))
      return "cache file truncated";
  }
  if (r.at != body) return "cache file has trailing bytes";
  g.charts = std::move(charts);
  return "";
}

std::string write_cache(const std::filesystem::path& dir, const std::filesystem::path& file,
                        const std::string& key, const StaticGeometry& g) {
  static std::atomic<std::uint64_t> counter{0};
  std::vector<std::uint8_t> b;
  put_span(b, kMagic, 8);
  put(b, kBakeFormatVersion);
  put(b, std::uint32_t(0));
  put_span(b, key.data(), key.size());
  put(b, std::uint64_t(g.charts.size()));
  for (const LightmapChart& ch : g.charts) {
    put(b, std::uint32_t(ch.width));
    put(b, std::uint32_t(ch.height));
    put(b, ch.any_visible);
    put(b, std::uint16_t(0));
    put_span(b, ch.visible.data(), ch.visible.size());
    put_span(b, reinterpret_cast<const float*>(ch.indirect.data()), 3 * ch.indirect.size());
  }
  const std::string sum = sha256_hex(std::span<const std::uint8_t>(b.data(), b.size()));
  b.insert(b.end(), sum.begin(), sum.end());
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return "could not create cache directory '" + dir.string() + "': " + ec.message();
  std::filesystem::path tmp = file;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
    out.close();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      return "could not write cache file '" + tmp.string() + "'";
    }
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    return "could not rename the cache file into '" + file.string() + "': " + ec.message();
  }
  return "";
}

}  // namespace

std::string bake_cache_key(const Scene& scene, const StaticGeometry& statics,
                           const BakeOptions& options) {
  std::vector<std::uint8_t> b;
  b.reserve(1 << 16);  // also keeps g++ 12 from false -Wstringop-overflow warnings below
  put_str(b, "synmov static light bake");
  put(b, kBakeFormatVersion);
  // The constants the result depends on, so that changing one changes the key.
  put(b, kPlaneNormalTolerance);
  put(b, kPlaneOffsetTolerance);
  put(b, kSurfaceOffset);
  put(b, kMaxRayDistance);
  put(b, kBakeSeed);
  put(b, static_cast<std::uint64_t>(kLightBounceStream));
  put(b, options.texel_size);
  put(b, std::int32_t(options.bounce_rays));
  put(b, std::uint64_t(scene.lights.size()));
  for (const PointLight& l : scene.lights) {
    put(b, l.position);
    put(b, l.intensity);
    put(b, l.constant);
    put(b, l.linear);
    put(b, l.quadratic);
    put(b, l.radius);
  }
  put(b, std::uint64_t(statics.materials.size()));
  for (const Material& m : statics.materials) put(b, m.albedo);
  put(b, std::uint64_t(statics.meshes.size()));
  for (const Mesh& m : statics.meshes) {
    put(b, std::uint64_t(m.positions.size()));
    put_span(b, m.positions.data(), m.positions.size());
    put(b, std::uint64_t(m.indices.size()));
    put_span(b, m.indices.data(), m.indices.size());
    put(b, std::int32_t(m.material));
  }
  return sha256_hex(std::span<const std::uint8_t>(b.data(), b.size()));
}

std::string default_light_cache_dir() {
  auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v ? std::string(v) : std::string();
  };
  if (std::string d = env("SYNMOV_CACHE_DIR"); !d.empty()) return d;
  if (std::string d = env("XDG_CACHE_HOME"); !d.empty()) return d + "/synmov";
  if (std::string d = env("HOME"); !d.empty()) return d + "/.cache/synmov";
  return "";
}

CachedBake bake_static_light_cached(const Scene& scene, const StaticGeometry& statics,
                                    const BakeOptions& options, std::string_view cache_dir) {
  validate_bake_options(options);
  CachedBake out;
  out.key = bake_cache_key(scene, statics, options);
  if (cache_dir.empty()) {
    out.geometry = bake_static_light(scene, statics, options);
    out.note = "no cache directory";
    return out;
  }
  const std::filesystem::path dir{std::string(cache_dir)};
  const std::filesystem::path file = dir / ("lightmap-" + out.key + ".bin");
  out.file = file.string();
  {
    light_detail::ChartLayout layout =
        light_detail::build_chart_layout(statics, options.texel_size);
    std::string why;
    try {
      why = read_cache(file, out.key, layout.geometry);
    } catch (const std::exception& e) {  // e.g. bad_alloc on a hostile size: rebake
      why = std::string("cache file unreadable: ") + e.what();
    }
    if (why.empty()) {
      out.geometry = std::move(layout.geometry);
      out.loaded = true;
      return out;
    }
    out.note = why;
  }
  out.geometry = bake_static_light(scene, statics, options);
  const std::string w = write_cache(dir, file, out.key, out.geometry);
  if (!w.empty()) out.note += out.note.empty() ? w : "; " + w;
  return out;
}

}  // namespace synmov
