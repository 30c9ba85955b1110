// Frames as the protocol carries them (serve.proto Frame), encoded once per view and channel set.
#pragma once

#include <string>

#include "synmov/serve.h"

namespace synmov::serve {

/// What a Frame message holds besides the images.
struct FrameMeta {
  int frame = 0;
  double time = 0.0;               ///< seconds
  const Camera* camera = nullptr;  ///< as rendered (PTZ pose applied, served size)
  PtzState pose;                   ///< (0, 0, 1) for a fixed camera
  bool moved = false;              ///< pose differs from the previous frame's
};

/// The serialized ViewMessage{frame} of `fb` with the channels `bits` (raw little-endian arrays;
/// serve.proto Image).
std::string encode_frame(const FrameMeta& meta, const FrameBuffers& fb, ChannelBits bits);

}  // namespace synmov::serve
