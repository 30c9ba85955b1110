// CDnet 2014 segmentation scoring by comparator.exe's rules (docs/scoring.md).
// Images are read through OpenImageIO directly rather than synmov::read_image8, because the
// scorer must refuse what read_image8 would quietly convert: 16-bit or 1-bit PNG, colour.
#include "synmov/score/segmentation.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "synmov/base/error.h"
#include "synmov/render/image_io.h"
#include "synmov/score/plot.h"

namespace synmov::score {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Pixels one frame may have: CDnet's largest videos are 720x576; 2^28 keeps a frame's counts
// and a long video's sums far inside int64 and a frame's memory under 256 MiB per image.
constexpr std::int64_t kMaxFramePixels = std::int64_t(1) << 28;

double ratio(std::int64_t num, std::int64_t den) {
  return den == 0 ? kNaN : double(num) / double(den);
}

std::string frame_number(int frame) {
  char b[16];
  std::snprintf(b, sizeof b, "%06d", frame);
  return b;
}

std::string size_text(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

// An 8-bit image file; `colour_ok` admits 3 or 4 channels besides 1. Every refusal names the
// file and what it holds.
Image<std::uint8_t> read_8bit(const fs::path& path, bool colour_ok) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": no such file");
  if (!fs::is_regular_file(path, ec)) throw Error(path.string() + ": not a regular file");
  check_png_complete(path);
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) throw Error(path.string() + ": cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 ||
      std::int64_t(spec.width) * spec.height > kMaxFramePixels)
    throw Error(path.string() + ": image size " + size_text(spec.width, spec.height) +
                " is out of range");
  const int bits = spec.get_int_attribute("oiio:BitsPerSample", int(spec.format.size() * 8));
  if (spec.format != OIIO::TypeDesc::UINT8 || bits != 8)
    throw Error(path.string() + ": " + std::to_string(bits) +
                "-bit samples; 8-bit (values 0..255) expected");
  const bool ok_channels =
      spec.nchannels == 1 || (colour_ok && (spec.nchannels == 3 || spec.nchannels == 4));
  if (!ok_channels)
    throw Error(path.string() + ": " + std::to_string(spec.nchannels) +
                " channels; one (grey) expected" + (colour_ok ? " (or RGB / RGBA)" : ""));
  Image<std::uint8_t> img(spec.width, spec.height, spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, img.pixels.data()))
    throw Error(path.string() + ": cannot decode image: " + in->geterror());
  in->close();
  return img;
}

// ROI.bmp as a one-channel mask, 255 inside: a pixel is inside when any colour channel is
// non-zero (alpha, if any, is not looked at).
Image<std::uint8_t> read_roi(const fs::path& path) {
  const Image<std::uint8_t> img = read_8bit(path, true);
  Image<std::uint8_t> mask(img.width, img.height, 1);
  const int colour = std::min(img.channels, 3);
  for (std::size_t i = 0; i < mask.pixels.size(); ++i) {
    bool inside = false;
    for (int c = 0; c < colour; ++c) inside = inside || img.pixels[i * img.channels + c] != 0;
    mask.pixels[i] = inside ? 255 : 0;
  }
  return mask;
}

std::string read_text(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(path.string() + ": no such file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(path.string() + ": cannot open");
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw Error(path.string() + ": cannot read");
  return ss.str();
}

// Rates as CDnet's stats.txt writes them ({0:1.10f}); NaN as "nan" (Python and numpy read it).
void append_rate(std::string& s, double v) {
  char b[40];
  if (std::isnan(v))
    std::snprintf(b, sizeof b, ",nan");
  else
    std::snprintf(b, sizeof b, ",%.10f", v);
  s += b;
}

void append_counts_and_rates(std::string& s, const SegmentationCounts& c) {
  for (std::int64_t v : {c.tp, c.fp, c.fn, c.tn, c.shadow_errors, c.shadow_pixels, c.non_binary})
    s += "," + std::to_string(v);
  const SegmentationMetrics m = segmentation_metrics(c);
  for (double v : {m.recall, m.specificity, m.fpr, m.fnr, m.pwc, m.precision, m.f_measure, m.fpr_s})
    append_rate(s, v);
}

constexpr const char* kCountRateColumns =
    "TP,FP,FN,TN,shadow_errors,shadow_pixels,non_binary,recall,specificity,FPR,FNR,PWC,precision,"
    "F_measure,FPR_S";

}  // namespace

bool is_cdnet_label(std::uint8_t v) {
  return v == kCdnetStatic || v == kCdnetShadow || v == kCdnetOutsideRoi || v == kCdnetUnknown ||
         v == kCdnetMotion;
}

SegmentationCounts& SegmentationCounts::operator+=(const SegmentationCounts& o) {
  tp += o.tp;
  fp += o.fp;
  fn += o.fn;
  tn += o.tn;
  shadow_errors += o.shadow_errors;
  shadow_pixels += o.shadow_pixels;
  non_binary += o.non_binary;
  outside_label_in_roi += o.outside_label_in_roi;
  return *this;
}

SegmentationMetrics segmentation_metrics(const SegmentationCounts& c) {
  SegmentationMetrics m;
  m.recall = ratio(c.tp, c.tp + c.fn);
  m.specificity = ratio(c.tn, c.tn + c.fp);
  m.fpr = ratio(c.fp, c.fp + c.tn);
  m.fnr = ratio(c.fn, c.tp + c.fn);
  const std::int64_t all = c.evaluated();
  m.pwc = all == 0 ? kNaN : 100.0 * double(c.fn + c.fp) / double(all);
  m.precision = ratio(c.tp, c.tp + c.fp);
  // Stats.py's form, 2 P R / (P + R): NaN when either is NaN, and when both are 0 (0 / 0).
  m.f_measure = 2.0 * (m.recall * m.precision) / (m.recall + m.precision);
  m.fpr_s = ratio(c.shadow_errors, c.shadow_pixels);
  return m;
}

SegmentationCounts count_segmentation_frame(const Image<std::uint8_t>& truth,
                                            const Image<std::uint8_t>& result,
                                            const Image<std::uint8_t>* roi) {
  if (truth.channels != 1 || result.channels != 1 || (roi && roi->channels != 1))
    throw Error("truth, result and ROI must have one channel (truth " +
                std::to_string(truth.channels) + ", result " + std::to_string(result.channels) +
                (roi ? ", ROI " + std::to_string(roi->channels) : std::string()) + ")");
  if (truth.width != result.width || truth.height != result.height)
    throw Error("result is " + size_text(result.width, result.height) + " pixels, truth " +
                size_text(truth.width, truth.height));
  if (roi && (roi->width != truth.width || roi->height != truth.height))
    throw Error("ROI is " + size_text(roi->width, roi->height) + " pixels, truth " +
                size_text(truth.width, truth.height));
  const std::size_t n = std::size_t(truth.width) * std::size_t(truth.height);
  if (truth.pixels.size() != n || result.pixels.size() != n || (roi && roi->pixels.size() != n))
    throw Error("an image's pixel buffer does not match its size");

  SegmentationCounts c;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t gt = truth.pixels[i];
    const std::uint8_t bin = result.pixels[i];
    if (!is_cdnet_label(gt)) {
      const int x = int(i % std::size_t(truth.width)), y = int(i / std::size_t(truth.width));
      throw Error("truth value " + std::to_string(gt) + " at pixel (" + std::to_string(x) + ", " +
                  std::to_string(y) + ") is no CDnet label (0, 50, 85, 170, 255)");
    }
    if (bin != 0 && bin != kCdnetForeground) ++c.non_binary;
    // comparator.exe: evaluated iff ROI != 0 and truth != 170. Without ROI.bmp the 85 label is
    // what says "outside" (CDnet's MATLAB code never counts 85).
    const bool inside = roi ? roi->pixels[i] != 0 : gt != kCdnetOutsideRoi;
    if (!inside || gt == kCdnetUnknown) continue;
    if (roi && gt == kCdnetOutsideRoi) ++c.outside_label_in_roi;
    const bool fg = bin == kCdnetForeground;
    if (gt == kCdnetMotion)
      ++(fg ? c.tp : c.fn);
    else
      ++(fg ? c.fp : c.tn);
    if (gt == kCdnetShadow) {
      ++c.shadow_pixels;
      if (fg) ++c.shadow_errors;
    }
  }
  return c;
}

TemporalRoi parse_temporal_roi(const std::string& text, const std::string& source) {
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  bool have = false;
  TemporalRoi r;
  while (std::getline(lines, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // written on Windows
    const std::string where = source + ": line " + std::to_string(number) + ": ";
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string t; words >> t;) w.push_back(t);
    if (w.empty()) continue;
    if (have) throw Error(where + "unexpected text '" + line + "' after the frame range");
    if (w.size() != 2)
      throw Error(where + "expected two frame numbers \"first last\", got '" + line + "'");
    long v[2];
    for (int k = 0; k < 2; ++k) {
      const std::string& t = w[std::size_t(k)];
      char* end = nullptr;
      errno = 0;
      v[k] = std::strtol(t.c_str(), &end, 10);
      if (t.empty() || *end != '\0' || errno != 0 || v[k] < 1 || v[k] > 99999999)
        throw Error(where + (k == 0 ? "first" : "last") + " frame '" + t +
                    "' is not a whole number in [1, 99999999] (frames are 1-based)");
    }
    if (v[0] > v[1])
      throw Error(where + "first frame " + std::to_string(v[0]) + " is after last frame " +
                  std::to_string(v[1]));
    r.first = int(v[0]);
    r.last = int(v[1]);
    have = true;
  }
  if (!have) throw Error(source + ": empty; expected one line \"first last\" (1-based frames)");
  return r;
}

std::string cdnet_truth_name(int frame) {
  return "gt" + frame_number(frame) + ".png";
}
std::string cdnet_result_name(int frame) {
  return "bin" + frame_number(frame) + ".png";
}

SegmentationScore score_segmentation_folder(const fs::path& truth_dir, const fs::path& result_dir) {
  std::error_code ec;
  if (!fs::is_directory(truth_dir, ec))
    throw Error(truth_dir.string() + ": not a folder (the CDnet video folder, --truth)");
  if (!fs::is_directory(result_dir, ec))
    throw Error(result_dir.string() + ": not a folder (the result frames, --result)");
  const fs::path gt_dir = truth_dir / "groundtruth";
  if (!fs::is_directory(gt_dir, ec))
    throw Error(gt_dir.string() + ": no such folder (CDnet's groundtruth/gtNNNNNN.png)");

  SegmentationScore s;
  const fs::path troi = truth_dir / "temporalROI.txt";
  s.range = parse_temporal_roi(read_text(troi), troi.string());

  const fs::path roi_path = truth_dir / "ROI.bmp";
  Image<std::uint8_t> roi;
  s.roi_from_file = fs::exists(roi_path, ec);
  if (s.roi_from_file) roi = read_roi(roi_path);

  s.frames.reserve(std::size_t(s.range.last - s.range.first + 1));
  for (int f = s.range.first; f <= s.range.last; ++f) {
    const fs::path gt_path = gt_dir / cdnet_truth_name(f);
    const fs::path bin_path = result_dir / cdnet_result_name(f);
    if (!fs::exists(gt_path, ec))
      throw Error(gt_path.string() + ": missing: frame " + std::to_string(f) +
                  " is in the temporal ROI " + std::to_string(s.range.first) + ".." +
                  std::to_string(s.range.last) + " of " + troi.string() +
                  " but has no ground truth");
    if (!fs::exists(bin_path, ec)) {
      std::string hint;
      for (const char* ext : {".jpg", ".jpeg", ".bmp", ".ppm"}) {
        fs::path other = bin_path;
        other.replace_extension(ext);
        if (fs::exists(other, ec)) {
          hint = " (there is " + other.filename().string() + ": synmov reads PNG results only)";
          break;
        }
      }
      throw Error(bin_path.string() + ": missing: the result has no frame " + std::to_string(f) +
                  " of the temporal ROI " + std::to_string(s.range.first) + ".." +
                  std::to_string(s.range.last) + " (" + troi.string() + ")" + hint);
    }
    const Image<std::uint8_t> gt = read_8bit(gt_path, false);
    const Image<std::uint8_t> bin = read_8bit(bin_path, false);
    if (s.frames.empty()) {
      s.width = gt.width;
      s.height = gt.height;
      if (s.roi_from_file && (roi.width != gt.width || roi.height != gt.height))
        throw Error(roi_path.string() + ": " + size_text(roi.width, roi.height) +
                    " pixels; the ground truth " + gt_path.filename().string() + " is " +
                    size_text(gt.width, gt.height));
    } else if (gt.width != s.width || gt.height != s.height) {
      throw Error(gt_path.string() + ": " + size_text(gt.width, gt.height) +
                  " pixels; the first ground-truth frame " + cdnet_truth_name(s.range.first) +
                  " is " + size_text(s.width, s.height));
    }
    if (bin.width != gt.width || bin.height != gt.height)
      throw Error(bin_path.string() + ": " + size_text(bin.width, bin.height) +
                  " pixels; the ground truth " + gt_path.filename().string() + " is " +
                  size_text(gt.width, gt.height));
    FrameSegmentation fr;
    fr.frame = f;
    try {
      fr.counts = count_segmentation_frame(gt, bin, s.roi_from_file ? &roi : nullptr);
    } catch (const Error& e) {
      throw Error(gt_path.string() + ": " + e.what());
    }
    s.total += fr.counts;
    s.frames.push_back(fr);
  }
  return s;
}

std::string segmentation_per_frame_csv(const SegmentationScore& s) {
  std::string out = std::string("frame,") + kCountRateColumns + "\n";
  for (const FrameSegmentation& f : s.frames) {
    out += std::to_string(f.frame);
    append_counts_and_rates(out, f.counts);
    out += "\n";
  }
  return out;
}

std::string segmentation_overall_csv(const SegmentationScore& s) {
  std::string out = std::string("first,last,frames,width,height,roi,") + kCountRateColumns +
                    ",outside_label_in_roi\n";
  out += std::to_string(s.range.first) + "," + std::to_string(s.range.last) + "," +
         std::to_string(s.frames.size()) + "," + std::to_string(s.width) + "," +
         std::to_string(s.height) + "," + (s.roi_from_file ? "ROI.bmp" : "whole_frame");
  append_counts_and_rates(out, s.total);
  out += "," + std::to_string(s.total.outside_label_in_roi) + "\n";
  return out;
}

std::vector<std::string> segmentation_warnings(const SegmentationScore& s) {
  std::vector<std::string> w;
  if (!s.roi_from_file)
    w.push_back(
        "no ROI.bmp in the truth folder: the whole frame is the region of interest (pixels "
        "labelled 85 are not evaluated)");
  if (s.total.non_binary > 0) {
    int first = 0;
    for (const FrameSegmentation& f : s.frames)
      if (f.counts.non_binary > 0) {
        first = f.frame;
        break;
      }
    w.push_back(std::to_string(s.total.non_binary) +
                " result pixels are neither 0 nor 255 (first in " + cdnet_result_name(first) +
                "); they count as background, as in CDnet's comparator (only 255 is foreground)");
  }
  if (s.total.outside_label_in_roi > 0)
    w.push_back(std::to_string(s.total.outside_label_in_roi) +
                " ground-truth pixels labelled 85 (outside the region of interest) lie inside "
                "ROI.bmp; they are evaluated as background, as in CDnet's comparator");
  return w;
}

std::string segmentation_summary(const SegmentationScore& s) {
  const SegmentationCounts& c = s.total;
  const SegmentationMetrics m = segmentation_metrics(c);
  char b[1024];
  std::snprintf(b, sizeof b,
                "frames %d..%d (%zu), %dx%d, region of interest: %s\n"
                "TP %lld  FP %lld  FN %lld  TN %lld  shadow errors %lld of %lld shadow pixels\n"
                "Recall %.6f  Specificity %.6f  FPR %.6f  FNR %.6f  PWC %.6f %%\n"
                "Precision %.6f  F-measure %.6f  FPR-S %.6f\n",
                s.range.first, s.range.last, s.frames.size(), s.width, s.height,
                s.roi_from_file ? "ROI.bmp" : "whole frame", (long long)c.tp, (long long)c.fp,
                (long long)c.fn, (long long)c.tn, (long long)c.shadow_errors,
                (long long)c.shadow_pixels, m.recall, m.specificity, m.fpr, m.fnr, m.pwc,
                m.precision, m.f_measure, m.fpr_s);
  std::string out = b;
  for (const std::string& w : segmentation_warnings(s)) out += "warning: " + w + "\n";
  return out;
}

Image<std::uint8_t> segmentation_error_plot(const SegmentationScore& s, std::string* warning) {
  LinePlot p;
  p.title = "Errors per frame (CDnet 2014 comparator rules)";
  p.x_label = "frame";
  p.y_label = "pixels";
  PlotSeries fp{"false positives", {214, 39, 40}, {}};
  PlotSeries fn{"false negatives", {31, 119, 180}, {}};
  PlotSeries se{"shadow errors (shadow as motion)", {255, 127, 14}, {}};
  for (const FrameSegmentation& f : s.frames) {
    p.x.push_back(f.frame);
    fp.y.push_back(double(f.counts.fp));
    fn.y.push_back(double(f.counts.fn));
    se.y.push_back(double(f.counts.shadow_errors));
  }
  p.series = {fp, fn, se};
  PlotImage img = render_line_plot(p);
  if (warning) *warning = img.warning;
  return std::move(img.image);
}

std::string write_segmentation_outputs(const SegmentationScore& s, const fs::path& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir, ec))
    throw Error(out_dir.string() + ": cannot create the output folder: " + ec.message());
  // Everything is formed before the first file is written.
  const std::string per_frame = segmentation_per_frame_csv(s);
  const std::string overall = segmentation_overall_csv(s);
  std::string warning;
  const Image<std::uint8_t> plot = segmentation_error_plot(s, &warning);
  write_file_atomic(out_dir / "per_frame.csv", per_frame);
  write_file_atomic(out_dir / "overall.csv", overall);
  write_png(out_dir / "errors.png", plot);
  return warning;
}

}  // namespace synmov::score
