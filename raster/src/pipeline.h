// Private data structures of the software rasterizer (see docs/rasterization.md).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "synmov/lib.h"
#include "synmov/raster.h"

namespace synmov::raster {

/// 8 sub-pixel bits, as llvmpipe's FIXED_ORDER.
inline constexpr int kFixedOrder = 8;
inline constexpr int kFixedOne = 1 << kFixedOrder;
/// 64x64 pixel tiles, as llvmpipe's TILE_SIZE.
inline constexpr int kTileOrder = 6;
inline constexpr int kTileSize = 1 << kTileOrder;
/// Perspective-interpolated vertex attributes: world xyz, normal xyz, uv, lightmap (chart
/// texels; set up exactly like uv, docs/shading.md).
inline constexpr int kNumAttribs = 10;

/// A vertex as the draw module holds it: clip position, window position (x, y, z, 1/w) and the
/// attributes.
struct ClipVertex {
  float clip[4];
  float win[4];
  float attr[kNumAttribs];
  std::uint32_t clipmask;
};

/// Plane a(x, y) = a0 + dadx * x + dady * y over integer pixel coordinates (pixel centres).
struct Plane {
  float a0, dadx, dady;
};

/// A triangle after clipping and setup, ready to be binned. Edge i runs from vertex i to
/// vertex i+1 of llvmpipe's reordered (positive-area) vertex order. The edge function at
/// pixel (px, py) is E_i = c[i] + step_x[i] * px + step_y[i] * py; the pixel centre is inside
/// when E_i > 0 for all three (the fill-rule bias is already in c).
struct SetupTri {
  std::int64_t c[3];
  std::int32_t step_x[3], step_y[3];
  std::int32_t x0, y0, x1, y1;  ///< inclusive pixel bounding box, clamped to the framebuffer
  Plane z;                      ///< window depth plane
  Plane oow;                    ///< 1/w plane (gl_FragCoord.w), set for metric depth or shading
  std::uint32_t batch;          ///< index into DrawList::batches
  std::uint32_t shade;          ///< index into the attribute planes (when shading), or kNoShade
  bool front;                   ///< front facing (counter-clockwise in GL window coordinates)
};
inline constexpr std::uint32_t kNoShade = 0xffffffffu;

/// Planes needed for shading: the attributes pre-multiplied by 1/w, as llvmpipe's setup
/// computes them (perspective correction divides by the 1/w plane, SetupTri::oow).
struct ShadePlanes {
  Plane attr[kNumAttribs];
};

/// Output of the setup stage for one contiguous chunk of input triangles.
struct SetupChunk {
  std::vector<SetupTri> tris;
  std::vector<ShadePlanes> shade;
  /// bins[tile] = indices into `tris`, in submission order.
  std::vector<std::vector<std::uint32_t>> bins;
};

struct SetupParams {
  int width = 0, height = 0;
  bool need_oow_plane = false;    ///< metric depth or shading
  bool need_attr_planes = false;  ///< shading (RGB, or the shadow by-products)
  ClipInterpolation clip_interpolation = ClipInterpolation::kDivide;
};

/// Vertex stage: clip masks and window positions of every vertex of the list, in list order.
void process_vertices(const DrawList& list, std::size_t begin, std::size_t end,
                      std::vector<ClipVertex>& out);

/// One input triangle in submission order: its first index in DrawList::indices and its batch.
struct TriRef {
  std::uint32_t first_index, batch;
};

/// Clips, sets up and bins triangles [tri_begin, tri_end) of `tri_refs` into `chunk`.
void setup_triangles(const DrawList& list, const std::vector<ClipVertex>& verts,
                     const std::vector<TriRef>& tri_refs, std::size_t tri_begin,
                     std::size_t tri_end, const SetupParams& params, SetupChunk& chunk);

/// A plane evaluated at pixel (px, py) as llvmpipe's fragment shader does (lp_bld_interp.c,
/// attribs_update_simple): a = fma(dady, y, fma(dadx, x, a0)), x first.
inline float eval_plane(const Plane& p, float px, float py) {
  return std::fma(p.dady, py, std::fma(p.dadx, px, p.a0));
}

/// Window depth as llvmpipe stores it in a Z24 buffer: the plane at the pixel centre, clamped
/// to [0, 1] (a NaN counts as 1), times 16777215.0f in float, rounded half to even
/// (lp_build_clamped_float_to_unsigned_norm for 24 = mantissa + 1 bits).
inline std::uint32_t depth24_from_float(float z) {
  z = z < 1.0f ? z : 1.0f;  // also maps NaN to 1
  z = z > 0.0f ? z : 0.0f;
  const float s = z * 16777215.0f;
  // Round half to even without a libm call: below 2^23, adding and subtracting 2^23 rounds to
  // an integer in the default rounding mode (exactly cvtps2dq's result); from 2^23 on every
  // float is already an integer. Written as selects so that loops over it vectorize.
  constexpr float k2p23 = 8388608.0f;
  const float r = (s + k2p23) - k2p23;
  return static_cast<std::uint32_t>(static_cast<std::int32_t>(s < k2p23 ? r : s));
}

/// Round half to even of |v| < 2^22 (cvtps2dq in the default rounding mode), as an integer.
inline std::int32_t round_even_small(float v) {
  constexpr float kMagic = 12582912.0f;  // 1.5 * 2^23: sums stay in [2^23, 2^24), spacing 1
  return static_cast<std::int32_t>((v + kMagic) - kMagic);
}
inline std::uint32_t depth24_at(const Plane& z, int px, int py) {
  return depth24_from_float(eval_plane(z, float(px), float(py)));
}

/// Exact sRGB tables shared by the shading code (docs/shading.md).
struct SrgbTables {
  float decode[256];     ///< sRGB byte -> linear, the IEC 61966-2-1 curve in double, rounded
  float threshold[257];  ///< [k] = smallest float with linear_to_srgb8 >= k (k = 1..255);
                         ///< [0] = -inf, [256] = +inf
  /// bucket[b] = linear_to_srgb8 of the float with bit pattern b << 16 (b <= 0x3f80): the
  /// value at the bottom of the bucket; within a bucket the encode rises by at most 2 steps
  /// (in fact 1: a bucket spans 1/128 of an octave), found by comparing with the thresholds.
  std::uint8_t bucket[(0x3f800000u >> 16) + 1];
  SrgbTables();
  /// Exactly linear_to_srgb8(x) (NaN and x <= 0 give 0, x >= 1 gives 255).
  std::uint8_t encode(float x) const {
    if (!(x > 0.0f)) return 0;
    if (x >= 1.0f) return 255;
    std::uint32_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    unsigned k = bucket[bits >> 16];
    // Within one bucket the encode rises by at most 2 (checked when the table is built), so two
    // branch-free steps finish it.
    k += x >= threshold[k + 1];
    k += x >= threshold[k + 1];
    return std::uint8_t(k);
  }
};
const SrgbTables& srgb_tables();

/// Everything a tile worker reads (shared, immutable while tiles run) and the outputs it
/// writes (each tile only its own pixels).
struct FrameContext {
  const DrawList* list = nullptr;
  const std::vector<SetupChunk>* chunks = nullptr;
  ChannelMask channels = 0;
  bool coverage = false;  ///< count coverage instead of resolving visibility
  bool use_simd = true;   ///< AVX2/FMA kernels allowed (used when the CPU has them)
  FrameBuffers* out = nullptr;
  Image<std::uint16_t>* coverage_out = nullptr;
  /// Shadow volumes set up and binned like the scene (null: no shadow work); batch b of the
  /// volume list belongs to light light_of_batch[b]. shadow_out (may be null) receives the
  /// per-pixel light mask.
  const std::vector<SetupChunk>* shadow_chunks = nullptr;
  const std::vector<int>* light_of_batch = nullptr;
  Image<std::uint16_t>* shadow_out = nullptr;
  /// Non-null: the shadow by-products (lost, darkened; docs/shading.md) are wanted, so pixels
  /// with a non-zero stencil mask are shaded even when RGB is not requested.
  ShadowShading* shading_out = nullptr;
  const SrgbTables* srgb = nullptr;
};

/// Packs (chunk, triangle) into a 32-bit id; kNoTri marks an empty pixel.
inline constexpr std::uint32_t kNoTri = 0xffffffffu;
inline constexpr int kChunkShift = 24;
inline constexpr std::uint32_t kMaxChunkTris = 1u << kChunkShift;

/// Length of each per-pixel shading array in TileScratch: a tile plus one cache line, so that
/// the twenty-odd arrays the shading streams through together start in different L1 cache sets
/// (with a length of exactly 16 KiB they would all share one set and evict each other).
inline constexpr int kShadeStride = kTileSize * kTileSize + 16;

/// Per-worker tile memory (about 700 KiB), reused from tile to tile.
struct TileScratch {
  std::uint32_t z[kTileSize * kTileSize];
  std::uint32_t id[kTileSize * kTileSize];
  std::uint32_t count[kTileSize * kTileSize];
  // Pixels queued for shading, structure of arrays: world xyz, unit normal xyz (facing the
  // viewer), uv; their material, output pixel, baked light (V per light, E), irradiance.
  float sh[8][kShadeStride];
  std::uint32_t material[kShadeStride];
  std::uint32_t batch[kShadeStride];  ///< index into DrawList::batches
  std::uint32_t local[kShadeStride];  ///< index in the tile, ly * kTileSize + lx
  std::uint32_t pixel[kShadeStride];  ///< output pixel index, y * width + x (row 0 top)
  /// V[l] of docs/shading.md for lights l < kMaxBakedLights of the list, and E (`indirect`):
  /// written when the pixel is queued for batches with a chart, filled from the batch only
  /// where a loop reads them per pixel otherwise (fill_factor_rows in tile.cpp).
  float vis[kMaxBakedLights][kShadeStride];
  /// Bit l (l < kMaxBakedLights): V[l] != 0, the only lights that can contribute (a light with
  /// V = 0 adds exactly 0 and is skipped; docs/shading.md).
  std::uint32_t active[kShadeStride];
  float indirect[3][kShadeStride];  ///< E
  float irr[3][kShadeStride];
  float full[3][kShadeStride];           ///< irradiance without the shadow mask
  std::uint32_t lost[kShadeStride];      ///< docs/shading.md `lost`
  std::uint32_t shadowed[kShadeStride];  ///< light mask of each queued pixel
  /// Depth-fail stencil counters of the light being counted (low byte = GL's 8-bit stencil).
  std::int32_t stencil[kTileSize * kTileSize];
  std::uint16_t shadow_mask[kTileSize * kTileSize];  ///< bit l: in light l's shadow
};

/// Rasterizes, depth-tests and resolves tile `tile` (tx, ty in tiles) into the outputs.
/// Uses FMA instructions when the CPU has them and the library's std::fma otherwise; both round
/// identically (a fused multiply-add is exactly rounded by definition).
void process_tile(const FrameContext& frame, int tile, int tx, int ty, TileScratch& scratch);

}  // namespace synmov::raster
