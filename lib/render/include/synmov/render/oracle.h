// synmov render: ground truth derived from the rendered id channels.
#pragma once

#include <cstdint>
#include <vector>
#include "synmov/base/image.h"

namespace synmov {

/// Axis-aligned box of the visible pixels of one id, in pixels: [x0, x1) x [y0, y1), row 0 top.
struct IdBox {
  std::uint16_t id = 0;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  std::int64_t pixels = 0;  ///< number of visible pixels with this id
};

/// Boxes of every non-zero id present in `ids`, sorted by id.
std::vector<IdBox> visible_boxes(const Image<std::uint16_t>& ids);

}  // namespace synmov
