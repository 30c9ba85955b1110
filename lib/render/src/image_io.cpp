// Image files through OpenImageIO; every write goes to a temporary beside the target and is
// renamed over it only when complete.
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <system_error>

#include "synmov/render.h"

namespace synmov {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kTempMark = ".tmp-";

fs::path temp_beside(const fs::path& path) {
  // Hidden (leading '.'), and the extension kept last so OpenImageIO picks the format from the
  // name: ".000001.png.tmp-4242.png". is_temporary_name recognises exactly this shape.
  fs::path tmp = path;
  return tmp.replace_filename("." + path.filename().string() + std::string(kTempMark) +
                              std::to_string(::getpid()) + path.extension().string());
}

// fsync of a file or folder by name. A rename is only durable once the data it points at is on
// disk (file) and the new directory entry is (folder): without both, a crash can leave the final
// name pointing at an empty or partial file on some file systems.
void sync_path(const fs::path& p, bool directory) {
  const int fd = ::open(p.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) throw Error(p.string() + ": cannot open to sync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // Some file systems (and /dev/null-like targets) cannot sync a folder; the file's data is
  // what matters for completeness, so only a file's failure is an error.
  if (rc != 0 && !directory) throw Error(p.string() + ": fsync failed: " + std::strerror(err));
}

void commit(const fs::path& tmp, const fs::path& path) {
  std::error_code ec;
  try {
    sync_path(tmp, false);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(path.string() + ": cannot rename temporary into place: " + ec.message());
  }
  sync_path(path.has_parent_path() ? path.parent_path() : fs::path("."), true);
}

// PNG encoder settings: a fixed row filter and the fastest zlib work, measured by bench/io on
// museum frames (640x480, two frames x two cameras, against OpenImageIO's default of zlib level
// 6 with libpng's adaptive filter choice, in the same run; docs/performance.md "Writing files").
// libpng's adaptive choice tries all five filters on every row and costs more than the
// deflating: fixing the filter is most of the gain. Still lossless (PNG is), and zlib and
// libpng are deterministic for fixed settings: the same image gives the same bytes on the same
// library versions; any PNG reader (OpenCV, numpy through it, OpenImageIO) reads the files.
struct PngSettings {
  int zlib_level;        ///< 1 (fastest) .. 9 (smallest)
  int filter;            ///< libpng's PNG_FILTER_* flag (png.h): the one filter of every row
  const char* strategy;  ///< OpenImageIO's "compression" (zlib strategy), "" = Z_DEFAULT
};
// libpng's filter flags (png.h), spelled out so that only OpenImageIO's headers are needed.
constexpr int kPngFilterSub = 0x10, kPngFilterUp = 0x20;
// 8-bit images (rgb, colour-coded ids, labels): level 1 with the Sub filter. rgb: 0.18-0.19x
// the default's encode time at 1.43x its size (about 10 against 55 ms, 168 against 118 KiB,
// three runs); labels and colour-coded ids (files of a few KiB, whose few ms are mostly
// per-file costs): 0.25-0.7x the time at 2.6-3x the size (still under 8 KiB).
constexpr PngSettings kPng8Settings{1, kPngFilterSub, ""};
// 16-bit ids and masks (instance, object, shadow: flat regions): the Up filter and zlib's
// run-length strategy (zlib's Z_RLE ignores the level): 0.32-0.63x the default's time at
// 1.15-1.27x its size (about 2.5 against 2.1 KiB); Sub at level 1 is no faster and 2.9-3.1x
// the size.
constexpr PngSettings kPng16Settings{1, kPngFilterUp, "rle"};

template <class T>
void write_oiio(const fs::path& path, const Image<T>& img, OIIO::TypeDesc type,
                const std::vector<std::string>& names, const ImageAttributes& attributes = {},
                const PngSettings* png = nullptr) {
  if (img.width <= 0 || img.height <= 0 ||
      img.pixels.size() != std::size_t(img.width) * img.height * img.channels)
    throw Error(path.string() + ": refusing to write an empty or inconsistent image");
  const fs::path tmp = temp_beside(path);
  // create() wants a format name or a file name; a bare ".png" extension matches no writer.
  auto out = OIIO::ImageOutput::create(path.filename().string());
  if (!out) throw Error(path.string() + ": no image writer for this extension");
  OIIO::ImageSpec spec(img.width, img.height, img.channels, type);
  if (!names.empty()) spec.channelnames = names;
  if (type == OIIO::TypeDesc::FLOAT) spec.attribute("compression", "zip");
  // An empty DateTime keeps OpenImageIO from stamping the time of writing into the header
  // (OpenEXR): files are byte-reproducible.
  spec.attribute("DateTime", "");
  for (const auto& [name, value] : attributes) spec.attribute(name, value);
  if (png) {
    // Integer attributes: OpenImageIO reads these two with get_int_attribute.
    spec.attribute("png:compressionLevel", png->zlib_level);
    spec.attribute("png:filter", png->filter);
    if (*png->strategy) spec.attribute("compression", png->strategy);
  }
  bool ok = out->open(tmp.string(), spec) && out->write_image(type, img.pixels.data());
  ok = out->close() && ok;
  if (!ok) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Error(path.string() + ": cannot write image: " + out->geterror());
  }
  commit(tmp, path);
}

template <class T>
Image<T> read_oiio(const fs::path& path, OIIO::TypeDesc type) {
  check_png_complete(path);
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) throw Error(path.string() + ": cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 ||
      std::int64_t(spec.width) * spec.height * spec.nchannels > (std::int64_t(1) << 31))
    throw Error(path.string() + ": image size out of range");
  Image<T> img(spec.width, spec.height, spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, type, img.pixels.data()))
    throw Error(path.string() + ": cannot decode image: " + in->geterror());
  in->close();
  return img;
}

}  // namespace

void check_png_complete(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return;  // the decoder names a file it cannot open
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  unsigned char sig[8] = {};
  f.read(reinterpret_cast<char*>(sig), 8);
  if (f.gcount() != 8 || std::memcmp(sig, kSignature, 8) != 0) return;  // not a PNG
  f.seekg(0, std::ios::end);
  const std::uint64_t size = std::uint64_t(f.tellg());
  std::uint64_t at = 8;
  const auto fail = [&](const std::string& what) {
    throw Error(path.string() + ": cannot read image: truncated PNG: " + what + " (the file has " +
                std::to_string(size) + " bytes)");
  };
  for (;;) {
    unsigned char head[8];
    if (at + 8 > size) fail("no chunk header at byte " + std::to_string(at) + ", and no IEND");
    f.seekg(std::streamoff(at));
    f.read(reinterpret_cast<char*>(head), 8);
    if (f.gcount() != 8) fail("cannot read the chunk header at byte " + std::to_string(at));
    const std::uint64_t length = (std::uint64_t(head[0]) << 24) | (std::uint64_t(head[1]) << 16) |
                                 (std::uint64_t(head[2]) << 8) | std::uint64_t(head[3]);
    const std::string type(reinterpret_cast<const char*>(head + 4), 4);
    // Header, data, CRC.
    if (at + 12 + length > size)
      fail("chunk '" + type + "' at byte " + std::to_string(at) + " needs " +
           std::to_string(12 + length) + " bytes");
    at += 12 + length;
    if (type == "IEND") return;
  }
}

void write_png(const fs::path& path, const Image<std::uint8_t>& img) {
  write_oiio(path, img, OIIO::TypeDesc::UINT8, {}, {}, &kPng8Settings);
}
void write_jpeg(const fs::path& path, const Image<std::uint8_t>& img, int quality) {
  if (quality < 1 || quality > 100)
    throw Error(path.string() + ": JPEG quality " + std::to_string(quality) +
                " is outside [1, 100]");
  write_oiio(path, img, OIIO::TypeDesc::UINT8, {},
             {{"Compression", "jpeg:" + std::to_string(quality)}});
}
void write_bmp(const fs::path& path, const Image<std::uint8_t>& img) {
  write_oiio(path, img, OIIO::TypeDesc::UINT8, {});
}
void write_png16(const fs::path& path, const Image<std::uint16_t>& img) {
  write_oiio(path, img, OIIO::TypeDesc::UINT16, {}, {}, &kPng16Settings);
}
void write_exr(const fs::path& path, const Image<float>& img, const ImageAttributes& attributes) {
  std::vector<std::string> names;
  if (img.channels == 1)
    names = {"Y"};
  else if (img.channels == 3)
    names = {"R", "G", "B"};
  write_oiio(path, img, OIIO::TypeDesc::FLOAT, names, attributes);
}

namespace {

// The .npy header (format 1.0): magic, version, a little-endian uint16 header length, then a
// Python dict literal padded with spaces and ended by '\n' so that the data starts on a
// multiple of 64 bytes (NEP 1).
template <class T>
void write_npy_typed(const fs::path& path, const Image<T>& img, const char* descr) {
  if (img.width <= 0 || img.height <= 0 ||
      img.pixels.size() != std::size_t(img.width) * img.height * img.channels)
    throw Error(path.string() + ": refusing to write an empty or inconsistent image");
  static_assert(std::endian::native == std::endian::little, "npy writer assumes little-endian");
  std::string shape = "(" + std::to_string(img.height) + ", " + std::to_string(img.width);
  shape += img.channels == 1 ? ")" : ", " + std::to_string(img.channels) + ")";
  std::string dict =
      std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  constexpr std::size_t kPrefix = 10;  // magic (6) + version (2) + header length (2)
  const std::size_t total = (kPrefix + dict.size() + 1 + 63) / 64 * 64;
  dict.append(total - kPrefix - dict.size() - 1, ' ');
  dict += '\n';
  std::string bytes = "\x93NUMPY";
  bytes += char(1);
  bytes += char(0);
  bytes += char(dict.size() & 0xff);
  bytes += char(dict.size() >> 8);
  bytes += dict;
  bytes.append(reinterpret_cast<const char*>(img.pixels.data()), img.pixels.size() * sizeof(T));
  write_file_atomic(path, bytes);
}

}  // namespace

void write_npy(const fs::path& path, const Image<float>& img) {
  write_npy_typed(path, img, "<f4");
}
void write_npy(const fs::path& path, const Image<std::uint8_t>& img) {
  write_npy_typed(path, img, "|u1");
}
void write_npy(const fs::path& path, const Image<std::uint16_t>& img) {
  write_npy_typed(path, img, "<u2");
}
Image<std::uint8_t> read_image8(const fs::path& path) {
  return read_oiio<std::uint8_t>(path, OIIO::TypeDesc::UINT8);
}
Image<std::uint16_t> read_image16(const fs::path& path) {
  return read_oiio<std::uint16_t>(path, OIIO::TypeDesc::UINT16);
}
Image<float> read_imagef(const fs::path& path) {
  return read_oiio<float>(path, OIIO::TypeDesc::FLOAT);
}

void write_file_atomic(const fs::path& path, std::string_view bytes) {
  const fs::path tmp = temp_beside(path);
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw Error(path.string() + ": cannot open for writing");
    f.write(bytes.data(), std::streamsize(bytes.size()));
    f.flush();
    if (!f) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error(path.string() + ": write failed");
    }
  }
  commit(tmp, path);
}

bool is_temporary_name(std::string_view name, int* pid) {
  if (name.size() < 2 || name.front() != '.') return false;
  const auto mark = name.rfind(kTempMark);
  if (mark == std::string_view::npos || mark < 2) return false;
  std::size_t i = mark + kTempMark.size();
  long value = 0;
  const std::size_t digits_start = i;
  while (i < name.size() && name[i] >= '0' && name[i] <= '9' && i - digits_start < 10)
    value = value * 10 + (name[i++] - '0');
  if (i == digits_start) return false;
  // What follows the pid is the final name's extension, or nothing.
  const std::string_view rest = name.substr(i);
  const std::string_view final_name = name.substr(1, mark - 1);
  const auto dot = final_name.rfind('.');
  const std::string_view ext = dot == std::string_view::npos ? "" : final_name.substr(dot);
  if (rest != ext) return false;
  if (pid) *pid = int(value);
  return true;
}

std::array<std::uint8_t, 3> id_colour(std::uint32_t id) {
  if (id == 0) return {0, 0, 0};
  // Golden-angle hue walk keeps neighbouring ids far apart; full saturation, bright value.
  const double h = std::fmod(double(id) * 137.50776405, 360.0) / 60.0;
  const double v = 0.95, s = 0.55 + 0.4 * double((id * 2654435761u) >> 28) / 15.0;
  const double c = v * s, x = c * (1.0 - std::fabs(std::fmod(h, 2.0) - 1.0)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (int(h)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  auto q = [&](double t) { return std::uint8_t(std::lround((t + m) * 255.0)); };
  return {q(r), q(g), q(b)};
}

Image<std::uint8_t> colourise_ids(const Image<std::uint16_t>& ids) {
  Image<std::uint8_t> out(ids.width, ids.height, 3);
  for (int y = 0; y < ids.height; ++y)
    for (int x = 0; x < ids.width; ++x) {
      const auto c = id_colour(ids.at(x, y));
      for (int k = 0; k < 3; ++k) out.at(x, y, k) = c[k];
    }
  return out;
}

}  // namespace synmov
