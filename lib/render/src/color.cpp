#include <cmath>
#include <cstring>
#include <limits>

#include "synmov/render.h"

namespace synmov {

std::uint8_t linear_to_srgb8(float linear) {
  // NaN and negatives map to 0, values above 1 to 255.
  if (!(linear > 0.0f)) return 0;
  if (linear >= 1.0f) return 255;
  const double l = linear;
  const double s = l <= 0.0031308 ? 12.92 * l : 1.055 * det::pow(l, 1.0 / 2.4) - 0.055;
  return std::uint8_t(std::floor(s * 255.0 + 0.5));
}

float srgb8_to_linear(std::uint8_t byte) {
  const double s = byte / 255.0;
  return float(s <= 0.04045 ? s / 12.92 : det::pow((s + 0.055) / 1.055, 2.4));
}

const std::array<float, 256>& srgb8_thresholds() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t;
    t[0] = -std::numeric_limits<float>::infinity();
    // linear_to_srgb8 is monotonic non-decreasing in x, so bisection over the ordered bit
    // patterns of [0, 1] finds the exact step of every output byte.
    for (int k = 1; k < 256; ++k) {
      std::uint32_t lo = 0, hi = 0x3f800000u;  // bits of 0.0f (encodes to 0), 1.0f (to 255)
      while (hi - lo > 1) {
        const std::uint32_t mid = lo + (hi - lo) / 2;
        float x;
        std::memcpy(&x, &mid, sizeof x);
        if (linear_to_srgb8(x) >= k)
          hi = mid;
        else
          lo = mid;
      }
      std::memcpy(&t[k], &hi, sizeof hi);
    }
    return t;
  }();
  return table;
}

ChannelMask parse_channels(std::string_view list) {
  ChannelMask mask = 0;
  std::size_t start = 0;
  while (start <= list.size()) {
    std::size_t end = list.find(',', start);
    if (end == std::string_view::npos) end = list.size();
    const std::string_view name = list.substr(start, end - start);
    if (name == "rgb")
      mask |= kChannelRgb;
    else if (name == "depth")
      mask |= kChannelDepth;
    else if (name == "instance")
      mask |= kChannelInstance;
    else if (name == "object")
      mask |= kChannelObject;
    else if (name == "shadow")
      mask |= kChannelShadow;
    else if (name == "labels")
      mask |= kChannelLabels;
    else if (name == "all")
      mask |= kAllChannels;
    else
      throw Error("unknown channel '" + std::string(name) +
                  "' (known: rgb, depth, instance, object, shadow, labels, all)");
    start = end + 1;
  }
  return mask;
}

}  // namespace synmov
