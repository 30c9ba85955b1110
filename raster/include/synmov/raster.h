// synmov software rasterizer: a deterministic, tile-binned CPU renderer of a DrawList that
// reproduces Mesa 22.3 llvmpipe (OSMesa, rendering into an FBO, window y up) pixel for pixel on
// coverage, 24-bit window depth and ids. The rules it follows (clipping, viewport transform,
// 8-bit sub-pixel snapping, fill rule, depth plane with llvmpipe's fused multiply-adds, 24-bit
// conversion, tiles and threads) are written down in docs/rasterization.md; shading (RGB and
// float depth, held to small tolerances against GL) in docs/shading.md.
#pragma once

#include <cstdint>
#include <memory>
#include <string_view>

#include "synmov/lib.h"

namespace synmov {

/// Name the software backend reports from Renderer::name().
inline constexpr std::string_view kSoftwareRendererName = "software";

/// Which formula the clipper uses for the point where an edge crosses a frustum plane. Both
/// interpolate from the vertex nearer the plane (Mesa's draw/draw_pipe_clip.c); they differ in
/// the float operations. kDivide (t = d_near / (d_near - d_far), chosen by comparing the two
/// distances) is what Mesa 22.3.6 llvmpipe on this project's machines was measured to do (see
/// tests/raster/raster_vs_gl_test.cpp); kReciprocal (t = d * (1 / (d - d_prev)), chosen by
/// t < 0.5) is the form in some other Mesa releases, kept for comparison runs.
enum class ClipInterpolation { kDivide, kReciprocal };

/// Options of the software renderer that are not per frame.
struct SoftwareRasterConfig {
  ClipInterpolation clip_interpolation = ClipInterpolation::kDivide;
  /// Use the AVX2/FMA tile kernels when the CPU has them. false forces the baseline x86-64
  /// kernels (std::fma from the C library); the output is the same either way (tested).
  bool use_simd = true;
};

/// The software renderer. render() throws Error when the draw list is invalid: size not in
/// [1, kMaxImageSide] x [1, kMaxImageSide] (validate_draw_list), a non-finite clip coordinate, an
/// index out of range, an index count that is not a multiple of 3, a material or texture index out
/// of range, more than 268 million triangles; or when RenderOptions::threads < 1. It never returns
/// partial buffers. One render at a time per renderer object (calls are serialised); separate
/// objects may render concurrently.
std::unique_ptr<Renderer> make_software_renderer();
std::unique_ptr<Renderer> make_software_renderer(const SoftwareRasterConfig& config);

/// Coverage counts for fill-rule tests: for every pixel (row 0 = top), how many triangles of the
/// list cover its centre after clipping, with no depth test (so a pixel of two overlapping
/// triangles counts 2, and a watertight mesh gives exactly 1 inside). Counts saturate at 65535.
/// Same inputs, rules and errors as Renderer::render; `threads` >= 1, output independent of it.
Image<std::uint16_t> rasterize_coverage(const DrawList& list, int threads = 1,
                                        const SoftwareRasterConfig& config = {});

}  // namespace synmov
