// synmov render: sRGB encoding and decoding shared by both backends.
#pragma once

#include <array>
#include <cstdint>

namespace synmov {
/// Linear [0,1] to 8-bit sRGB, exactly rounded from the IEC 61966-2-1 curve (a table of 4096
/// entries is not used: the result is computed in double and rounded half up).
std::uint8_t linear_to_srgb8(float linear);

/// sRGB byte to linear: the IEC 61966-2-1 curve evaluated in double, rounded once to float.
/// Both backends decode textures with exactly these values.
float srgb8_to_linear(std::uint8_t byte);

/// Exact steps of linear_to_srgb8: [k] is the smallest float x with linear_to_srgb8(x) >= k for
/// k = 1..255; [0] = -inf. Both backends build their encode tables from it so that every byte
/// they write equals linear_to_srgb8 of the float they shaded.
const std::array<float, 256>& srgb8_thresholds();

}  // namespace synmov
