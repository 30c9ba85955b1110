// synmov render: output channels, render options, frame buffers and the backend interface.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include "synmov/base/image.h"
#include "synmov/render/draw_list.h"

namespace synmov {

/// Output channels; each is computed only when requested.
enum Channel : std::uint32_t {
  kChannelRgb = 1u << 0,       ///< 8-bit sRGB, 3 channels
  kChannelDepth = 1u << 1,     ///< float32 metres along the optical axis, +inf where empty;
                               ///< also fills window_depth (24-bit GL depth, 0xffffff empty)
  kChannelInstance = 1u << 2,  ///< uint16 person id, 0 = none
  kChannelObject = 1u << 3,    ///< uint16 static object id, 0 = none
  kChannelShadow = 1u << 4,    ///< uint16 bit mask of blocked lights (bit l = light l, l < 16)
                               ///< and uint16 id of the person casting it (docs/shadows.md)
  kChannelLabels = 1u << 5,    ///< uint8 CDnet 2014 labels (0, 50, 85, 170, 255)
};
using ChannelMask = std::uint32_t;
/// Every channel above (what "all" names).
inline constexpr ChannelMask kAllChannels = kChannelRgb | kChannelDepth | kChannelInstance |
                                            kChannelObject | kChannelShadow | kChannelLabels;
/// Parses "rgb,depth,instance,object,shadow,labels" (any of them, comma-separated) or "all"
/// (kAllChannels). Throws Error on an unknown name.
ChannelMask parse_channels(std::string_view list);

struct RenderOptions {
  ChannelMask channels = kChannelRgb;
  int threads = 1;  ///< worker threads, >= 1; output does not depend on it
  /// Labels channel: mark a one-pixel band (170) outside every person boundary.
  bool label_boundary_band = false;
  /// Labels channel: region of interest; pixels outside it are labelled 85. Either a mask of
  /// the frame's size (non-zero = inside), or the rectangle [x0, x1) x [y0, y1) (row 0 top),
  /// used when x1 > x0. Neither given: the whole frame is the region.
  const Image<std::uint8_t>* roi_mask = nullptr;
  std::array<int, 4> roi_rect{0, 0, 0, 0};
};

struct FrameBuffers {
  Image<std::uint8_t> rgb;            ///< 3 channels
  Image<float> depth;                 ///< metres
  Image<std::uint32_t> window_depth;  ///< round(d * 0xffffff), 24 bits
  Image<std::uint16_t> instance;
  Image<std::uint16_t> object;
  /// bit l set: light l blocked and the pixel visibly darker for it (docs/shadows.md;
  /// kChannelShadow)
  Image<std::uint16_t> shadow;
  /// The raw stencil mask (bit l: inside light l's shadow volumes), for checks of the volumes
  /// against ray casts (kChannelShadow)
  Image<std::uint16_t> shadow_stencil;
  Image<std::uint16_t> shadow_instance;  ///< person whose shadow it is, 0 = none (kChannelShadow)
  Image<std::uint8_t> labels;            ///< CDnet 2014 labels (kChannelLabels)
};

/// A render backend. Implementations: raster (software) and gl_backend (OSMesa).
class Renderer {
 public:
  virtual ~Renderer() = default;
  virtual std::string_view name() const = 0;
  /// Renders a draw list. Throws Error on invalid input; never returns partial buffers.
  virtual FrameBuffers render(const DrawList& list, const RenderOptions& options) = 0;
};

}  // namespace synmov
