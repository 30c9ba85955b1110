// The write path of `synmov render` and `synmov dataset`, on real frames: the built-in museum
// with its people (frames 400 and 800, the first two cameras, 640x480, software renderer,
// texel 0.25 m), each image kind written as those commands write it.
//
// 1. PNG encoder settings through OpenImageIO (the library's writer): zlib level 1, 3, 6
//    (OpenImageIO's default, the baseline) and 9, the row filter at the chosen level (libpng's
//    adaptive choice among all five, or one fixed filter) and zlib's RLE / Huffman-only
//    strategies. Per image kind: encode + write to a file (no fsync) per image, median of
//    SYNMOV_BENCH_RUNS (5) rounds after one warm-up round, the candidates taking turns within
//    each round so that load drift hits them alike; file size; both against the baseline.
//    Every candidate's file is read back (OpenImageIO) and must hold the same pixels, and
//    written twice it must give the same bytes: the benchmark exits 1 otherwise.
// 2. The library's writers end to end (write_png / write_png16 / write_jpeg / write_exr: the
//    settings of image_io.cpp, temporary, fsync of the file, rename, fsync of the folder).
// 3. The fsyncs of that commit alone: write_file_atomic of each kind's encoded bytes against
//    the same bytes written and renamed without any fsync.
//
// Files go to --dir (default ./io_bench.tmp, that is the file system of the folder it runs
// in: run it from the build folder), removed at the end.
//
// Usage: io_bench [--dir D] [--threads T]   (T: render and bake workers, default 2)
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <variant>
#include <vector>

#include "bench_harness.h"
#include "synmov/lib.h"
#include "synmov/raster.h"
#include "synmov/world.h"

using namespace synmov;
namespace fs = std::filesystem;

namespace {

// libpng's filter flags (png.h), named here so that the benchmark needs no libpng headers.
constexpr int kFilterNone = 0x08, kFilterSub = 0x10, kFilterUp = 0x20, kFilterPaeth = 0x80;

struct Candidate {
  std::string name;
  int level = -1;        ///< png:compressionLevel, -1 = not set (OpenImageIO's default, 6)
  int filter = -1;       ///< png:filter (libpng flags), -1 = not set (adaptive, all five)
  std::string strategy;  ///< "compression" (zlib strategy: rle, huffman), "" = default
};

// One image kind: the images of every frame and camera, 8- or 16-bit.
struct Kind {
  std::string name;
  std::vector<Image<std::uint8_t>> u8;
  std::vector<Image<std::uint16_t>> u16;
  std::size_t count() const { return u8.empty() ? u16.size() : u8.size(); }
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string file_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

// Writes one image as write_oiio does (same spec, no DateTime), with the candidate's settings
// and without the atomic commit. Returns false on an OpenImageIO error.
template <class T>
bool encode(const fs::path& path, const Image<T>& img, const Candidate& c) {
  const OIIO::TypeDesc type = sizeof(T) == 1 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
  auto out = OIIO::ImageOutput::create(path.filename().string());
  if (!out) return false;
  OIIO::ImageSpec spec(img.width, img.height, img.channels, type);
  spec.attribute("DateTime", "");
  if (c.level >= 0) spec.attribute("png:compressionLevel", c.level);
  if (c.filter >= 0) spec.attribute("png:filter", c.filter);
  if (!c.strategy.empty()) spec.attribute("compression", c.strategy);
  bool ok = out->open(path.string(), spec) && out->write_image(type, img.pixels.data());
  return out->close() && ok;
}

template <class T>
bool same_pixels(const fs::path& path, const Image<T>& img) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) return false;
  const OIIO::ImageSpec& s = in->spec();
  if (s.width != img.width || s.height != img.height || s.nchannels != img.channels) return false;
  std::vector<T> back(img.pixels.size());
  const OIIO::TypeDesc type = sizeof(T) == 1 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
  const bool ok = in->read_image(0, 0, 0, s.nchannels, type, back.data());
  in->close();
  return ok && back == img.pixels;
}

struct Result {
  double ms = 0;     ///< per image, median over rounds
  double bytes = 0;  ///< per image, mean over images
  bool lossless = true, reproducible = true, written = true;
};

// Times every candidate on every image of the kind; checks read-back and reproducibility once.
std::vector<Result> run_kind(const Kind& k, const std::vector<Candidate>& cands,
                             const fs::path& dir, int runs) {
  std::vector<Result> res(cands.size());
  std::vector<std::vector<double>> times(cands.size());
  const auto write_all = [&](std::size_t c, const std::string& tag) {
    bool ok = true;
    for (std::size_t i = 0; i < k.count(); ++i) {
      const fs::path p =
          dir / (k.name + "_" + std::to_string(c) + "_" + std::to_string(i) + tag + ".png");
      ok = (k.u8.empty() ? encode(p, k.u16[i], cands[c]) : encode(p, k.u8[i], cands[c])) && ok;
    }
    return ok;
  };
  for (int r = -1; r < runs; ++r)  // r = -1: the warm-up round, untimed
    for (std::size_t c = 0; c < cands.size(); ++c) {
      const auto t0 = std::chrono::steady_clock::now();
      res[c].written = write_all(c, "") && res[c].written;
      if (r >= 0) times[c].push_back(ms_since(t0) / double(k.count()));
    }
  for (std::size_t c = 0; c < cands.size(); ++c) {
    res[c].ms = median(times[c]);
    res[c].written = write_all(c, "_again") && res[c].written;
    double bytes = 0;
    for (std::size_t i = 0; i < k.count(); ++i) {
      const std::string stem = k.name + "_" + std::to_string(c) + "_" + std::to_string(i);
      const fs::path p = dir / (stem + ".png"), q = dir / (stem + "_again.png");
      bytes += double(fs::file_size(p));
      res[c].lossless =
          (k.u8.empty() ? same_pixels(p, k.u16[i]) : same_pixels(p, k.u8[i])) && res[c].lossless;
      res[c].reproducible = file_bytes(p) == file_bytes(q) && res[c].reproducible;
      fs::remove(p);
      fs::remove(q);
    }
    res[c].bytes = bytes / double(k.count());
  }
  return res;
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2;
  fs::path dir = fs::current_path() / "io_bench.tmp";
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--threads") == 0) threads = std::max(1, std::atoi(argv[i + 1]));
    if (std::strcmp(argv[i], "--dir") == 0) dir = argv[i + 1];
  }
  const int runs = bench::runs_from_env(5);
  fs::create_directories(dir);

  // The frames: rgb, instance ids, labels and the shadow mask as `synmov render` writes them,
  // and the colour-coded ids (instance_vis) it writes beside them.
  const Scene scene = builtin_museum();
  WorldOptions wo;
  wo.threads = threads;
  wo.bake_cache = "";
  World world(scene, wo);
  auto renderer = make_software_renderer();
  Kind rgb{"rgb", {}, {}}, vis{"instance_vis", {}, {}}, ids{"instance", {}, {}},
      labels{"labels", {}, {}}, shadow{"shadow", {}, {}};
  std::vector<Image<float>> depths;
  const int cameras = std::min<int>(2, int(scene.cameras.size()));
  for (const int frame : {400, 800}) {
    const FrameContent content = world.people_at(frame);
    for (int c = 0; c < cameras; ++c) {
      RenderOptions o;
      o.channels = kAllChannels;
      o.threads = threads;
      FrameBuffers fb = world.render(*renderer, content, scene.cameras[std::size_t(c)], o);
      vis.u8.push_back(colourise_ids(fb.instance));
      rgb.u8.push_back(std::move(fb.rgb));
      ids.u16.push_back(std::move(fb.instance));
      labels.u8.push_back(std::move(fb.labels));
      shadow.u16.push_back(std::move(fb.shadow));
      depths.push_back(std::move(fb.depth));
    }
  }
  const int w = rgb.u8.front().width, h = rgb.u8.front().height;

  // Index 0 is the baseline: today's call, no attribute (OpenImageIO: level 6, adaptive filter).
  const std::vector<Candidate> cands = {
      {"default (level 6)", -1, -1, ""},
      {"level 1", 1, -1, ""},
      {"level 3", 3, -1, ""},
      {"level 6", 6, -1, ""},
      {"level 9", 9, -1, ""},
      {"level 1, filter none", 1, kFilterNone, ""},
      {"level 1, filter sub", 1, kFilterSub, ""},
      {"level 1, filter up", 1, kFilterUp, ""},
      {"level 1, filter paeth", 1, kFilterPaeth, ""},
      {"level 1, rle", 1, -1, "rle"},
      {"level 3, filter sub", 3, kFilterSub, ""},
      {"level 3, filter up", 3, kFilterUp, ""},
      {"level 1, filter none, rle", 1, kFilterNone, "rle"},
      {"level 1, filter sub, rle", 1, kFilterSub, "rle"},
      {"level 1, filter up, rle", 1, kFilterUp, "rle"},
      {"level 1, filter paeth, rle", 1, kFilterPaeth, "rle"},
      {"level 1, huffman", 1, -1, "huffman"},
  };
  bool all_ok = true;
  bench::print_header("PNG settings, per image (museum frames 400 and 800, 2 cameras)");
  std::printf("%d x %d, %zu images per kind, median of %d rounds; ratios against the default\n", w,
              h, rgb.count(), runs);
  std::printf("%-14s %-26s %9s %9s %8s %8s %s\n", "kind", "setting", "ms", "KiB", "time", "size",
              "checks");
  for (const Kind* k : {&rgb, &vis, &ids, &labels, &shadow}) {
    const std::vector<Result> res = run_kind(*k, cands, dir, runs);
    for (std::size_t c = 0; c < cands.size(); ++c) {
      const Result& r = res[c];
      const bool ok = r.written && r.lossless && r.reproducible;
      all_ok = all_ok && ok;
      std::printf("%-14s %-26s %9.2f %9.1f %8.2f %8.2f %s\n", k->name.c_str(),
                  cands[c].name.c_str(), r.ms, r.bytes / 1024.0, r.ms / res[0].ms,
                  r.bytes / res[0].bytes,
                  ok ? "ok"
                     : (!r.written    ? "WRITE FAILED"
                        : !r.lossless ? "PIXELS DIFFER"
                                      : "BYTES DIFFER"));
    }
  }

  // The library's writers as the commands call them: image_io.cpp's settings and commit.
  bench::print_header("library writers end to end (temporary, fsync, rename, fsync folder)");
  std::printf("%-30s %9s %9s\n", "writer", "ms", "KiB");
  const auto time_writer = [&](const char* name, const char* ext, auto&& write_one) {
    std::vector<double> t;
    for (int r = -1; r < runs; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      for (std::size_t i = 0; i < rgb.count(); ++i)
        write_one(dir / ("lib_" + std::to_string(i) + ext), i);
      if (r >= 0) t.push_back(ms_since(t0) / double(rgb.count()));
    }
    double bytes = 0;
    for (std::size_t i = 0; i < rgb.count(); ++i) {
      const fs::path p = dir / ("lib_" + std::to_string(i) + ext);
      bytes += double(fs::file_size(p));
      fs::remove(p);
    }
    std::printf("%-30s %9.2f %9.1f\n", name, median(t), bytes / double(rgb.count()) / 1024.0);
  };
  time_writer("write_png rgb", ".png",
              [&](const fs::path& p, std::size_t i) { write_png(p, rgb.u8[i]); });
  time_writer("write_png instance_vis", ".png",
              [&](const fs::path& p, std::size_t i) { write_png(p, vis.u8[i]); });
  time_writer("write_png16 instance", ".png",
              [&](const fs::path& p, std::size_t i) { write_png16(p, ids.u16[i]); });
  time_writer("write_png labels", ".png",
              [&](const fs::path& p, std::size_t i) { write_png(p, labels.u8[i]); });
  time_writer("write_png16 shadow", ".png",
              [&](const fs::path& p, std::size_t i) { write_png16(p, shadow.u16[i]); });
  time_writer("write_jpeg rgb (quality 95)", ".jpg",
              [&](const fs::path& p, std::size_t i) { write_jpeg(p, rgb.u8[i], 95); });
  time_writer("write_exr depth (zip)", ".exr",
              [&](const fs::path& p, std::size_t i) { write_exr(p, depths[i]); });

  // The commit's fsyncs alone: the same bytes through write_file_atomic (fsync file, rename,
  // fsync folder) against an ofstream write and rename with no fsync, taking turns.
  bench::print_header("commit: fsync of file and folder, per file");
  std::printf("%-14s %9s %12s %12s %10s\n", "kind", "KiB", "no sync ms", "atomic ms", "fsyncs ms");
  for (const Kind* k : {&rgb, &ids, &labels}) {
    const fs::path src = dir / (k->name + "_src.png");
    if (k->u8.empty())
      write_png16(src, k->u16.front());
    else
      write_png(src, k->u8.front());
    const std::string bytes = file_bytes(src);
    std::vector<double> plain, atomic;
    for (int r = -1; r < runs; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      {
        std::ofstream f(dir / ".plain.tmp", std::ios::binary | std::ios::trunc);
        f.write(bytes.data(), std::streamsize(bytes.size()));
      }
      fs::rename(dir / ".plain.tmp", dir / "plain.png");
      const double a = ms_since(t0);
      t0 = std::chrono::steady_clock::now();
      write_file_atomic(dir / "atomic.png", bytes);
      const double b = ms_since(t0);
      if (r >= 0) plain.push_back(a), atomic.push_back(b);
    }
    const double mp = median(plain), ma = median(atomic);
    std::printf("%-14s %9.1f %12.3f %12.3f %10.3f\n", k->name.c_str(), double(bytes.size()) / 1024,
                mp, ma, ma - mp);
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (!all_ok) std::printf("\nFAILED: a setting did not read back or did not reproduce\n");
  return all_ok ? 0 : 1;
}
