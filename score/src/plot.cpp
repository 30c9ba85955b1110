// A line plot drawn with OpenImageIO's ImageBufAlgo: lines by render_line, text by render_text
// (FreeType) with one fixed font file, so the bytes depend only on the inputs, OIIO / FreeType
// and that font.
#include "synmov/score/plot.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "synmov/base/error.h"

namespace synmov::score {

namespace {

namespace IBA = OIIO::ImageBufAlgo;

// Where DejaVu Sans lies: Debian / Ubuntu (fonts-dejavu-core), Fedora (dejavu-sans-fonts), Arch
// (ttf-dejavu). Fixed paths, no font search: a search could pick another font on another
// machine and change the bytes.
constexpr const char* kFontPaths[] = {
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
};

// Text sizes, pixels (nominal font height).
constexpr int kTitleSize = 20;
constexpr int kTextSize = 15;
// Margins around the plot area, pixels: room for the title and y label above, the tick labels
// left and below, the x label below.
constexpr int kLeft = 84, kRight = 24, kTop = 76, kBottom = 64;
// Centre line of the legend row, pixels from the top (the title takes about 10 .. 34).
constexpr int kLegendY = 48;
constexpr int kTickLength = 6;

struct Rgb {
  float r, g, b;
};
constexpr Rgb kBlack{0.0f, 0.0f, 0.0f};
constexpr Rgb kGrid{0.88f, 0.88f, 0.88f};
constexpr Rgb kWhite{1.0f, 1.0f, 1.0f};

Rgb to_rgb(const std::array<std::uint8_t, 3>& c) {
  return {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f};
}

void line(OIIO::ImageBuf& buf, int x0, int y0, int x1, int y1, Rgb c) {
  const float col[3] = {c.r, c.g, c.b};
  IBA::render_line(buf, x0, y0, x1, y1, col, false);
}

void box(OIIO::ImageBuf& buf, int x0, int y0, int x1, int y1, Rgb c, bool fill) {
  const float col[3] = {c.r, c.g, c.b};
  IBA::render_box(buf, x0, y0, x1, y1, col, fill);
}

// False when FreeType could not draw the text (an unreadable font file).
bool text(OIIO::ImageBuf& buf, const std::string& font, int x, int y, const std::string& s,
          int size, OIIO::ImageBufAlgo::TextAlignX ax, OIIO::ImageBufAlgo::TextAlignY ay) {
  if (font.empty() || s.empty()) return true;
  const float col[3] = {0.0f, 0.0f, 0.0f};
  return IBA::render_text(buf, x, y, s, size, font, col, ax, ay);
}

// A tick value as text: integers without a decimal point, others with up to 6 significant digits.
std::string tick_label(double v) {
  char b[32];
  if (std::abs(v - std::round(v)) < 1e-9 * std::max(1.0, std::abs(v)))
    std::snprintf(b, sizeof b, "%.0f", std::round(v));
  else
    std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

std::string plot_font_path() {
  for (const char* p : kFontPaths) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) return p;
  }
  return "";
}

std::vector<double> nice_ticks(double lo, double hi, int target, bool integer) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || target < 1)
    throw Error("nice_ticks: the range must be finite and target >= 1");
  if (!(hi > lo)) hi = lo + 1.0;
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  double step = (norm <= 1.0 ? 1.0 : norm <= 2.0 ? 2.0 : norm <= 5.0 ? 5.0 : 10.0) * mag;
  if (integer) step = std::max(step, 1.0);
  const double first = std::floor(lo / step) * step;
  const long n = std::lround(std::ceil(hi / step) - std::floor(lo / step));
  std::vector<double> t;
  t.reserve(std::size_t(n) + 1);
  // Each tick from the first by multiplication: no accumulated rounding.
  for (long i = 0; i <= n; ++i) t.push_back(first + double(i) * step);
  return t;
}

PlotImage render_line_plot(const LinePlot& p) {
  if (p.width < kMinPlotWidth || p.height < kMinPlotHeight || p.width > 8192 || p.height > 8192)
    throw Error("plot: size " + std::to_string(p.width) + "x" + std::to_string(p.height) +
                " is outside " + std::to_string(kMinPlotWidth) + "x" +
                std::to_string(kMinPlotHeight) + " .. 8192x8192");
  if (p.x.empty()) throw Error("plot: no x values");
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    if (!std::isfinite(p.x[i]))
      throw Error("plot: x value " + std::to_string(i) + " is not finite");
    if (i > 0 && !(p.x[i] > p.x[i - 1])) throw Error("plot: x values must increase");
  }
  double ymin = 0.0, ymax = 0.0;
  for (const PlotSeries& s : p.series) {
    if (s.y.size() != p.x.size())
      throw Error("plot: series '" + s.label + "' has " + std::to_string(s.y.size()) +
                  " values for " + std::to_string(p.x.size()) + " x values");
    for (double v : s.y) {
      if (!std::isfinite(v)) throw Error("plot: series '" + s.label + "' has a non-finite value");
      ymin = std::min(ymin, v);
      ymax = std::max(ymax, v);
    }
  }

  PlotImage out;
  const std::string font = plot_font_path();
  out.labelled = !font.empty();
  if (!out.labelled)
    out.warning =
        "no DejaVu Sans font found (Debian: apt-get install fonts-dejavu-core); the plot has no "
        "text";

  OIIO::ImageBuf buf(OIIO::ImageSpec(p.width, p.height, 3, OIIO::TypeDesc::UINT8));
  box(buf, 0, 0, p.width - 1, p.height - 1, kWhite, true);

  // Plot area in pixels: x0 .. x1 left to right, y0 (top) .. y1 (bottom).
  const int ax0 = kLeft, ax1 = p.width - 1 - kRight, ay0 = kTop, ay1 = p.height - 1 - kBottom;
  const std::vector<double> yt = nice_ticks(ymin, ymax, 6, true);
  const double ylo = yt.front(), yhi = yt.back();
  double xlo = p.x.front(), xhi = p.x.back();
  if (!(xhi > xlo)) {  // one frame: centre it
    xlo -= 1.0;
    xhi += 1.0;
  }
  const auto px = [&](double x) {
    return ax0 + int(std::lround((x - xlo) / (xhi - xlo) * (ax1 - ax0)));
  };
  const auto py = [&](double y) {
    return ay1 - int(std::lround((y - ylo) / (yhi - ylo) * (ay1 - ay0)));
  };

  using AX = IBA::TextAlignX;
  using AY = IBA::TextAlignY;
  bool text_ok = true;
  const auto label = [&](int x, int y, const std::string& str, int size, AX ax, AY ay) {
    if (!text(buf, font, x, y, str, size, ax, ay)) text_ok = false;
  };
  // Grid and y ticks.
  for (double v : yt) {
    const int y = py(v);
    line(buf, ax0, y, ax1, y, kGrid);
    line(buf, ax0 - kTickLength, y, ax0, y, kBlack);
    label(ax0 - kTickLength - 4, y, tick_label(v), kTextSize, AX::Right, AY::Center);
  }
  // x ticks: only those inside the range (the axis spans exactly the frames).
  for (double v : nice_ticks(xlo, xhi, 8, true)) {
    if (v < xlo || v > xhi) continue;
    const int x = px(v);
    line(buf, x, ay1, x, ay1 + kTickLength, kBlack);
    label(x, ay1 + kTickLength + 3, tick_label(v), kTextSize, AX::Center, AY::Top);
  }

  // Series: 2-pixel polylines (a dot for a single value), drawn in order, later on top.
  for (const PlotSeries& s : p.series) {
    const Rgb c = to_rgb(s.colour);
    if (p.x.size() == 1) {
      const int x = px(p.x[0]), y = py(s.y[0]);
      box(buf, x - 2, y - 2, x + 2, y + 2, c, true);
      continue;
    }
    for (std::size_t i = 1; i < p.x.size(); ++i) {
      const int xa = px(p.x[i - 1]), ya = py(s.y[i - 1]), xb = px(p.x[i]), yb = py(s.y[i]);
      line(buf, xa, ya, xb, yb, c);
      line(buf, xa, ya - 1, xb, yb - 1, c);
    }
  }

  // Axes on top of the data, then the text around them.
  line(buf, ax0, ay0, ax0, ay1, kBlack);
  line(buf, ax0, ay1, ax1, ay1, kBlack);
  label(p.width / 2, 10, p.title, kTitleSize, AX::Center, AY::Top);
  label(ax0, ay0 - 10, p.y_label, kTextSize, AX::Left, AY::Bottom);
  label((ax0 + ax1) / 2, p.height - 8, p.x_label, kTextSize, AX::Center, AY::Bottom);

  // Legend: one row between the title and the plot area, centred, so it never hides data: per
  // series a swatch and the label. Without a font the swatches alone keep the row's layout.
  if (!p.series.empty()) {
    constexpr int kSwatch = 24, kGap = 6, kSpacing = 28, kFallbackLabel = 120;
    std::vector<int> widths;
    int total = 0;
    for (const PlotSeries& s : p.series) {
      int w = kFallbackLabel;
      if (!font.empty()) {
        const OIIO::ROI r = IBA::text_size(s.label, kTextSize, font);
        // An empty label measures as the empty accumulator (xbegin INT_MAX, xend INT_MIN), whose
        // ROI::width() overflows an int: take the difference in 64 bits and keep it if sane.
        const long long text_width = (long long)r.xend - (long long)r.xbegin;
        if (r.defined() && text_width >= 0 && text_width <= p.width) w = int(text_width);
      }
      widths.push_back(w);
      total += kSwatch + kGap + w;
    }
    total += kSpacing * int(p.series.size() - 1);
    int x = std::max(ax0, (p.width - total) / 2);
    const int y = kLegendY;
    for (std::size_t i = 0; i < p.series.size(); ++i) {
      box(buf, x, y - 1, x + kSwatch, y + 1, to_rgb(p.series[i].colour), true);
      label(x + kSwatch + kGap, y, p.series[i].label, kTextSize, AX::Left, AY::Center);
      x += kSwatch + kGap + widths[i] + kSpacing;
    }
  }

  if (!text_ok) {
    out.labelled = false;
    out.warning = "the font " + font + " could not be drawn (" + buf.geterror() +
                  "); the plot's text is incomplete";
  }
  out.image = Image<std::uint8_t>(p.width, p.height, 3);
  if (!buf.get_pixels(OIIO::ROI(0, p.width, 0, p.height, 0, 1, 0, 3), OIIO::TypeDesc::UINT8,
                      out.image.pixels.data()))
    throw Error("plot: cannot read the drawn pixels back: " + buf.geterror());
  return out;
}

}  // namespace synmov::score
