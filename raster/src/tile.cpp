// Per-tile work: rasterize the tile's binned triangles in submission order with an early
// 24-bit depth test (visibility only: the winning triangle per pixel), then resolve the
// requested channels once per pixel (deferred shading: cost independent of overdraw).
// One thread owns a tile and writes only that tile's pixels of the outputs.
//
// The AVX2/FMA kernels exist only where x86 intrinsics do (SYNMOV_X86_KERNELS); elsewhere
// (aarch64, ...) the scalar loops run alone, which give the same bits: each kernel below does
// the scalar loop's IEEE operations in the same order.
#if defined(__x86_64__) || defined(__i386__)
#define SYNMOV_X86_KERNELS 1
#include <immintrin.h>
#else
#define SYNMOV_X86_KERNELS 0
#endif

#include <cmath>
#include <cstring>
#include <limits>

#include "pipeline.h"

namespace synmov::raster {

SrgbTables::SrgbTables() {
  for (int i = 0; i < 256; ++i) decode[i] = srgb8_to_linear(std::uint8_t(i));
  const std::array<float, 256>& steps = srgb8_thresholds();
  for (int k = 0; k < 256; ++k) threshold[k] = steps[k];
  threshold[256] = std::numeric_limits<float>::infinity();
  for (std::uint32_t b = 0; b <= (0x3f800000u >> 16); ++b) {
    const std::uint32_t bits = b << 16;
    float x;
    std::memcpy(&x, &bits, sizeof x);
    bucket[b] = linear_to_srgb8(x);
  }
  // encode() takes at most two steps above a bucket's base value.
  for (std::uint32_t b = 0; b < (0x3f800000u >> 16); ++b)
    SYNMOV_INVARIANT(bucket[b + 1] - bucket[b] <= 2, "srgb_bucket_spans_two_steps_at_most");
}

const SrgbTables& srgb_tables() {
  static const SrgbTables tables;
  return tables;
}

namespace {

inline float dot3(const float* a, const float* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// The shading formula of docs/shading.md, in the operation order of the GL backend's fragment
// shader (gl_backend/src/shaders.cpp), in three steps so that the light loop can run 8 pixels
// at a time: the surface (normal renormalised and flipped to the viewer), the irradiance (a
// plain loop over the lights, so that a later pass can leave out shadowed lights per pixel)
// and the colour (albedo, texture, clamp, sRGB).

// attr = perspective-correct world position, normal, uv -> unit normal facing the viewer.
[[gnu::always_inline]] inline void surface_normal(const float* attr, bool front, float* n) {
  n[0] = attr[3];
  n[1] = attr[4];
  n[2] = attr[5];
  const float len = std::sqrt(dot3(n, n));
  for (int c = 0; c < 3; ++c) n[c] = n[c] / len;
  if (!front)
    for (int c = 0; c < 3; ++c) n[c] = -n[c];
}

// ambient + sum over lights of intensity * (max(0, n.L) / (c + l d + q d^2)). Bit l of
// `shadowed` (lights l < kMaxShadowLights) leaves light l out: the pixel lies in its shadow.
[[gnu::always_inline]] inline void irradiance(const DrawList& list, const float* p, const float* n,
                                              float* irr, std::uint32_t shadowed = 0) {
  irr[0] = list.ambient.x;
  irr[1] = list.ambient.y;
  irr[2] = list.ambient.z;
  for (std::size_t li = 0; li < list.lights.size(); ++li) {
    if (li < std::size_t(kMaxShadowLights) && ((shadowed >> li) & 1u)) continue;
    const ShadingLight& l = list.lights[li];
    const float to_light[3] = {l.position.x - p[0], l.position.y - p[1], l.position.z - p[2]};
    const float d = std::sqrt(dot3(to_light, to_light));
    const float L[3] = {to_light[0] / d, to_light[1] / d, to_light[2] / d};
    const float cosine = std::max(0.0f, dot3(n, L));
    const float denom = l.attenuation.x + l.attenuation.y * d + l.attenuation.z * (d * d);
    const float k = cosine / denom;
    irr[0] += l.intensity.x * k;
    irr[1] += l.intensity.y * k;
    irr[2] += l.intensity.z * k;
  }
}

#if SYNMOV_X86_KERNELS
// The same as irradiance() for 8 pixels (structure of arrays; `shadowed` per pixel as there, or
// null for none), lane by lane the same IEEE operations in the same order, so the same bits (a
// shadowed lane keeps its previous sum, as the scalar loop's `continue` does): (x*x + y*y) + z*z,
// sqrtps, divps, max(dot, 0) (maxps returns the second operand, 0, for a NaN as std::max(0, NaN)
// does), (c + l*d) + q*(d*d). Returns how many of `count` pixels it did (a multiple of 8).
[[gnu::target("avx2,fma")]] inline int irradiance_avx2(const DrawList& list, const float* px,
                                                       const float* py, const float* pz,
                                                       const float* nx, const float* ny,
                                                       const float* nz, int count, float* ir,
                                                       float* ig, float* ib,
                                                       const std::uint32_t* shadowed) {
  const __m256 zero = _mm256_setzero_ps();
  const int n_maskable = int(std::min<std::size_t>(list.lights.size(), kMaxShadowLights));
  int k = 0;
  for (; k + 8 <= count; k += 8) {
    const __m256 Px = _mm256_loadu_ps(px + k), Py = _mm256_loadu_ps(py + k),
                 Pz = _mm256_loadu_ps(pz + k);
    const __m256 Nx = _mm256_loadu_ps(nx + k), Ny = _mm256_loadu_ps(ny + k),
                 Nz = _mm256_loadu_ps(nz + k);
    __m256 r = _mm256_set1_ps(list.ambient.x), g = _mm256_set1_ps(list.ambient.y),
           b = _mm256_set1_ps(list.ambient.z);
    const __m256i bits = shadowed != nullptr
                             ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(shadowed + k))
                             : _mm256_setzero_si256();
    for (std::size_t li = 0; li < list.lights.size(); ++li) {
      const ShadingLight& l = list.lights[li];
      const __m256 tx = _mm256_sub_ps(_mm256_set1_ps(l.position.x), Px);
      const __m256 ty = _mm256_sub_ps(_mm256_set1_ps(l.position.y), Py);
      const __m256 tz = _mm256_sub_ps(_mm256_set1_ps(l.position.z), Pz);
      const __m256 dd = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(tx, tx), _mm256_mul_ps(ty, ty)),
                                      _mm256_mul_ps(tz, tz));
      const __m256 d = _mm256_sqrt_ps(dd);
      const __m256 Lx = _mm256_div_ps(tx, d), Ly = _mm256_div_ps(ty, d), Lz = _mm256_div_ps(tz, d);
      const __m256 dot = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(Nx, Lx), _mm256_mul_ps(Ny, Ly)),
                                       _mm256_mul_ps(Nz, Lz));
      const __m256 cosine = _mm256_max_ps(dot, zero);
      const __m256 denom =
          _mm256_add_ps(_mm256_add_ps(_mm256_set1_ps(l.attenuation.x),
                                      _mm256_mul_ps(_mm256_set1_ps(l.attenuation.y), d)),
                        _mm256_mul_ps(_mm256_set1_ps(l.attenuation.z), _mm256_mul_ps(d, d)));
      const __m256 q = _mm256_div_ps(cosine, denom);
      const __m256 r1 = _mm256_add_ps(r, _mm256_mul_ps(_mm256_set1_ps(l.intensity.x), q));
      const __m256 g1 = _mm256_add_ps(g, _mm256_mul_ps(_mm256_set1_ps(l.intensity.y), q));
      const __m256 b1 = _mm256_add_ps(b, _mm256_mul_ps(_mm256_set1_ps(l.intensity.z), q));
      if (int(li) < n_maskable) {
        // Lanes whose bit li is set keep the old sums.
        const __m256i bit = _mm256_set1_epi32(int(1u << li));
        const __m256 off =
            _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(bits, bit), bit));
        r = _mm256_blendv_ps(r1, r, off);
        g = _mm256_blendv_ps(g1, g, off);
        b = _mm256_blendv_ps(b1, b, off);
      } else {
        r = r1;
        g = g1;
        b = b1;
      }
    }
    _mm256_storeu_ps(ir + k, r);
    _mm256_storeu_ps(ig + k, g);
    _mm256_storeu_ps(ib + k, b);
  }
  return k;
}
#endif  // SYNMOV_X86_KERNELS

// albedo (times the nearest texel, repeat wrap) * irradiance, clamped, sRGB-encoded.
[[gnu::always_inline]] inline void colour(const DrawList& list, const Material& m, float u, float v,
                                          const float* irr, const SrgbTables& srgb,
                                          std::uint8_t* rgb_out) {
  float albedo[3] = {m.albedo.x, m.albedo.y, m.albedo.z};
  if (m.texture >= 0) {
    const Image<std::uint8_t>& tex = (*list.textures)[m.texture];
    // Nearest texel, repeat wrap: texel i covers u in [i/w, (i+1)/w), row 0 at v = 0.
    const float fu = std::floor(u * float(tex.width));
    const float fv = std::floor(v * float(tex.height));
    // Clamp before the integer conversion so that absurd uvs cannot overflow it.
    constexpr float kBig = 1.0e9f;
    long i = long(std::max(-kBig, std::min(kBig, fu))) % tex.width;
    long j = long(std::max(-kBig, std::min(kBig, fv))) % tex.height;
    if (i < 0) i += tex.width;
    if (j < 0) j += tex.height;
    const std::uint8_t* t = &tex.pixels[(std::size_t(j) * tex.width + i) * 3];
    for (int c = 0; c < 3; ++c) albedo[c] = albedo[c] * srgb.decode[t[c]];
  }
  for (int c = 0; c < 3; ++c) {
    float x = albedo[c] * irr[c];
    x = std::min(std::max(x, 0.0f), 1.0f);
    rgb_out[c] = srgb.encode(x);
  }
}

#if SYNMOV_X86_KERNELS
// Depth test of pixels [xa, xb] of one row, 8 at a time: the same operations as the scalar loop
// (two fused multiply-adds, min 1, max 0, multiply by 16777215, cvtps2dq rounding half to even
// in the default mode, signed compare: all values are below 2^24), so the same bits. zrow and
// idrow point at the tile row's first pixel, which is pixel x0 of the frame (x0 <= xa).
[[gnu::target("avx2,fma")]] inline int depth_span_avx2(const Plane& z, float fy, int x0, int xa,
                                                       int xb, std::uint32_t id,
                                                       std::uint32_t* zrow, std::uint32_t* idrow) {
  const __m256 dadx = _mm256_set1_ps(z.dadx), a0 = _mm256_set1_ps(z.a0);
  const __m256 dady = _mm256_set1_ps(z.dady), vfy = _mm256_set1_ps(fy);
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  const __m256 scale = _mm256_set1_ps(16777215.0f);
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i vid = _mm256_set1_epi32(int(id));
  int px = xa;
  for (; px + 7 <= xb; px += 8) {
    const __m256 fx = _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_set1_epi32(px), iota));
    __m256 v = _mm256_fmadd_ps(dady, vfy, _mm256_fmadd_ps(dadx, fx, a0));
    v = _mm256_min_ps(v, one);   // v < 1 ? v : 1 (NaN -> 1)
    v = _mm256_max_ps(v, zero);  // v > 0 ? v : 0
    const __m256i z24 = _mm256_cvtps_epi32(_mm256_mul_ps(v, scale));
    __m256i* zp = reinterpret_cast<__m256i*>(zrow + (px - x0));
    __m256i* ip = reinterpret_cast<__m256i*>(idrow + (px - x0));
    const __m256i old = _mm256_loadu_si256(zp);
    const __m256i pass = _mm256_cmpgt_epi32(old, z24);
    _mm256_storeu_si256(zp, _mm256_blendv_epi8(old, z24, pass));
    _mm256_storeu_si256(ip, _mm256_blendv_epi8(_mm256_loadu_si256(ip), vid, pass));
  }
  return px;
}

// Depth-fail stencil update of pixels [xa, xb] of one row, 8 at a time: the same depth values
// as the scalar loop (see depth_span_avx2); a lane whose test fails (not z24 < stored) adds
// `delta` to its counter. zrow and srow point at the tile row's first pixel, pixel x0 of the
// frame (x0 <= xa). Returns the first pixel not done.
[[gnu::target("avx2,fma")]] inline int stencil_span_avx2(const Plane& z, float fy, int x0, int xa,
                                                         int xb, std::int32_t delta,
                                                         const std::uint32_t* zrow,
                                                         std::int32_t* srow) {
  const __m256 dadx = _mm256_set1_ps(z.dadx), a0 = _mm256_set1_ps(z.a0);
  const __m256 dady = _mm256_set1_ps(z.dady), vfy = _mm256_set1_ps(fy);
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  const __m256 scale = _mm256_set1_ps(16777215.0f);
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i vdelta = _mm256_set1_epi32(delta);
  int px = xa;
  for (; px + 7 <= xb; px += 8) {
    const __m256 fx = _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_set1_epi32(px), iota));
    __m256 v = _mm256_fmadd_ps(dady, vfy, _mm256_fmadd_ps(dadx, fx, a0));
    v = _mm256_min_ps(v, one);
    v = _mm256_max_ps(v, zero);
    const __m256i z24 = _mm256_cvtps_epi32(_mm256_mul_ps(v, scale));
    const __m256i old = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(zrow + (px - x0)));
    const __m256i pass = _mm256_cmpgt_epi32(old, z24);
    __m256i* sp = reinterpret_cast<__m256i*>(srow + (px - x0));
    _mm256_storeu_si256(
        sp, _mm256_add_epi32(_mm256_loadu_si256(sp), _mm256_andnot_si256(pass, vdelta)));
  }
  return px;
}
#endif  // SYNMOV_X86_KERNELS

// ceil(n / d) and floor(n / d) for 0 <= n < 2^46, 0 < d < 2^31, as the exact integer
// quotients but through a double division (a 64-bit idiv costs several times more): the double
// quotient is within one of the exact one, and one correction step each way makes it exact.
inline std::int64_t ceil_div_pos(std::int64_t n, std::int64_t d) {
  std::int64_t k = std::int64_t(std::ceil(double(n) / double(d)));
  if (d * k < n) ++k;
  if (k > 0 && d * (k - 1) >= n) --k;
  return k;
}
inline std::int64_t floor_div_pos(std::int64_t n, std::int64_t d) {
  std::int64_t k = std::int64_t(std::floor(double(n) / double(d)));
  if (d * (k + 1) <= n) ++k;
  if (d * k > n) --k;
  return k;
}

// ey[i] = E_i - 1 at pixel (x0, y0), the form row_span takes (E - 1 >= 0 <=> E > 0).
inline void edges_at(const SetupTri& t, int x0, int y0, std::int64_t ey[3]) {
  for (int i = 0; i < 3; ++i)
    ey[i] = t.c[i] - 1 + std::int64_t(t.step_x[i]) * x0 + std::int64_t(t.step_y[i]) * y0;
}

// Exact covered span of one row: for each edge the pixels k = px - x0 in [0, width] with
// ey[i] + step_x[i] * k >= 0 form an interval, found by integer division; their intersection
// [lo, hi] is what testing every pixel would give, without the per-pixel tests. Empty when
// lo > hi. ey[i] = E_i - 1 at the row's first pixel (E - 1 >= 0 <=> E > 0).
inline void row_span(const std::int64_t ey[3], const std::int32_t step_x[3], int width, int& lo,
                     int& hi) {
  lo = 0;
  hi = width;
  for (int i = 0; i < 3; ++i) {
    const std::int64_t e = ey[i], sx = step_x[i];
    if (sx == 0) {
      if (e < 0) hi = -1;
    } else if (sx > 0) {
      if (e < 0) {
        const std::int64_t k = ceil_div_pos(-e, sx);
        if (k > lo) lo = int(std::min<std::int64_t>(k, width + 1));
      }
    } else if (e < 0) {
      hi = -1;
    } else {
      const std::int64_t k = floor_div_pos(e, -sx);
      if (k < hi) hi = int(k);
    }
  }
}

// The rows y0..y1 of triangle t, clipped to columns x0..x1: fn(py, xa, xb) for each row the
// triangle covers (pixels xa..xb), edge functions stepped exactly once per row.
template <class Fn>
[[gnu::always_inline]] inline void for_each_span(const SetupTri& t, int x0, int x1, int y0, int y1,
                                                 Fn&& fn) {
  std::int64_t ey[3];
  edges_at(t, x0, y0, ey);
  const int width = x1 - x0;
  for (int py = y0; py <= y1; ++py) {
    int lo, hi;
    row_span(ey, t.step_x, width, lo, hi);
    for (int i = 0; i < 3; ++i) ey[i] += t.step_y[i];
    if (lo <= hi) fn(py, x0 + lo, x0 + hi);
  }
}

// Depth-fail (Carmack's reverse) stencil counts of every light's shadow volumes over one tile,
// against the tile's final 24-bit depths: a volume fragment that fails the depth test (z24 >=
// stored, as GL_LESS fails) increments the light's counter on a back face and decrements it on
// a front face. GL's 8-bit GL_INCR_WRAP / GL_DECR_WRAP counter is the low byte of the 32-bit
// sum (addition modulo 2^32 keeps it modulo 256). A pixel is in light l's shadow when its
// counter ends non-zero. Volume triangles are rasterized with the same coverage and depth rules
// as the scene, so the counts equal GL's. The volume list holds the lights' triangles in light
// order (one batch each), so the bins see one light after the other and one counter plane
// suffices.
template <bool kAvx2>
[[gnu::always_inline]] inline void stencil_pass(const FrameContext& f, int px0, int py0, int tw,
                                                int th, TileScratch& s) {
  const std::vector<SetupChunk>& chunks = *f.shadow_chunks;
  const std::vector<int>& light_of_batch = *f.light_of_batch;
  const int tile =
      (py0 / kTileSize) * ((f.list->width + kTileSize - 1) / kTileSize) + px0 / kTileSize;
  std::memset(s.shadow_mask, 0, sizeof(std::uint16_t) * kTileSize * th);
  // Only fragments that fail the depth test count: a volume triangle whose depth over its part
  // of the tile stays below the tile's nearest stored depth changes nothing and is skipped.
  std::uint32_t zmin = 0xffffffu;
  for (int ly = 0; ly < th; ++ly)
    for (int lx = 0; lx < tw; ++lx) zmin = std::min(zmin, s.z[ly * kTileSize + lx]);
  std::uint32_t current = kNoShade;  // batch whose counts the plane holds
  const auto flush = [&] {
    if (current == kNoShade) return;
    const std::uint16_t bit = std::uint16_t(1u << light_of_batch[current]);
    for (int i = 0; i < kTileSize * th; ++i)
      if ((s.stencil[i] & 0xff) != 0) s.shadow_mask[i] |= bit;
  };
  for (const SetupChunk& ch : chunks) {
    for (const std::uint32_t ti : ch.bins[tile]) {
      const SetupTri& t = ch.tris[ti];
      if (t.batch != current) {
        // Batches only grow along the submission order (light order).
        SYNMOV_INVARIANT(current == kNoShade || t.batch > current, "volume_batches_in_order");
        flush();
        current = t.batch;
        std::memset(s.stencil, 0, sizeof(std::int32_t) * kTileSize * th);
      }
      const int x0 = std::max(t.x0, px0), x1 = std::min(t.x1, px0 + tw - 1);
      const int y0 = std::max(t.y0, py0), y1 = std::min(t.y1, py0 + th - 1);
      if (x0 > x1 || y0 > y1) continue;
      {
        // The plane is linear, so its largest value over the box is at a corner. Each pixel's
        // value is rounded twice (two fused multiply-adds, each within half an ulp of terms no
        // larger than |a0| + |dadx x| + |dady y|) and once more by the 24-bit conversion; the
        // slack below bounds that with a factor 4 to spare.
        const double mag = std::fabs(double(t.z.a0)) + std::fabs(double(t.z.dadx)) * x1 +
                           std::fabs(double(t.z.dady)) * y1;
        const double slack = mag * 0x1p-22 * 16777215.0 + 2.0;  // 24-bit depth units
        std::uint32_t zmax = 0;
        for (const int cx : {x0, x1})
          for (const int cy : {y0, y1}) zmax = std::max(zmax, depth24_at(t.z, cx, cy));
        if (double(zmax) + slack < double(zmin)) continue;
      }
      const std::int32_t delta = t.front ? -1 : 1;
      for_each_span(t, x0, x1, y0, y1, [&](int py, int xa, int xb) {
        // Row pointers at the tile row's first pixel (frame pixel px0), indexed by px - px0:
        // a pointer biased by -px0 would lie before the array, which is undefined.
        const int row = (py - py0) * kTileSize;
        const float fy = float(py);
        const std::uint32_t* zrow = &s.z[row];
        std::int32_t* srow = &s.stencil[row];
        int px = xa;
#if SYNMOV_X86_KERNELS
        if constexpr (kAvx2) px = stencil_span_avx2(t.z, fy, px0, px, xb, delta, zrow, srow);
#endif
        for (; px <= xb; ++px) {
          const std::uint32_t z24 =
              depth24_from_float(std::fma(t.z.dady, fy, std::fma(t.z.dadx, float(px), t.z.a0)));
          if (!(z24 < zrow[px - px0])) srow[px - px0] += delta;
        }
      });
    }
  }
  flush();
}

template <bool kCoverage, bool kAvx2>
[[gnu::always_inline]] inline void tile_impl(const FrameContext& f, int tile, int tx, int ty,
                                             TileScratch& s) {
  const DrawList& list = *f.list;
  const std::vector<SetupChunk>& chunks = *f.chunks;
  const int W = list.width, H = list.height;
  const int px0 = tx * kTileSize, py0 = ty * kTileSize;
  const int tw = std::min(kTileSize, W - px0), th = std::min(kTileSize, H - py0);
  for (int i = 0; i < kTileSize * th; ++i) {
    if (kCoverage) {
      s.count[i] = 0;
    } else {
      s.z[i] = 0xffffffu;
      s.id[i] = kNoTri;
    }
  }
  for (std::size_t c = 0; c < chunks.size(); ++c) {
    const SetupChunk& ch = chunks[c];
    for (const std::uint32_t ti : ch.bins[tile]) {
      const SetupTri& t = ch.tris[ti];
      const int x0 = std::max(t.x0, px0), x1 = std::min(t.x1, px0 + tw - 1);
      const int y0 = std::max(t.y0, py0), y1 = std::min(t.y1, py0 + th - 1);
      if (x0 > x1 || y0 > y1) continue;
      const std::uint32_t id = (std::uint32_t(c) << kChunkShift) | ti;
      for_each_span(t, x0, x1, y0, y1, [&](int py, int xa, int xb) {
        // Tile row start (frame pixel px0); pixel px is entry px - px0 (see stencil_pass).
        const int row = (py - py0) * kTileSize;
        if (kCoverage) {
          for (int px = xa; px <= xb; ++px)
            if (s.count[row + px - px0] < 0xffffu) ++s.count[row + px - px0];
          return;
        }
        const float fy = float(py);
        std::uint32_t* zrow = &s.z[row];
        std::uint32_t* idrow = &s.id[row];
        int px = xa;
#if SYNMOV_X86_KERNELS
        if constexpr (kAvx2) px = depth_span_avx2(t.z, fy, px0, xa, xb, id, zrow, idrow);
#endif
        for (; px <= xb; ++px) {
          const std::uint32_t z24 =
              depth24_from_float(std::fma(t.z.dady, fy, std::fma(t.z.dadx, float(px), t.z.a0)));
          const std::uint32_t old = zrow[px - px0];
          const bool pass = z24 < old;
          zrow[px - px0] = pass ? z24 : old;
          idrow[px - px0] = pass ? id : idrow[px - px0];
        }
      });
    }
  }
  // Shadow volumes: depth-fail stencil counting per light against this tile's final depths.
  const bool shadows = !kCoverage && f.shadow_chunks != nullptr;
  if (shadows) stencil_pass<kAvx2>(f, px0, py0, tw, th, s);
  // Resolve. GL row py (y up) is output row H - 1 - py (row 0 = top).
  if (kCoverage) {
    Image<std::uint16_t>& out = *f.coverage_out;
    for (int ly = 0; ly < th; ++ly)
      for (int lx = 0; lx < tw; ++lx)
        out.at(px0 + lx, H - 1 - (py0 + ly)) = std::uint16_t(s.count[ly * kTileSize + lx]);
    return;
  }
  FrameBuffers& out = *f.out;
  const bool want_rgb = f.channels & kChannelRgb, want_depth = f.channels & kChannelDepth;
  const bool want_inst = f.channels & kChannelInstance, want_obj = f.channels & kChannelObject;
  int n_shade = 0;  // pixels queued for shading (structure of arrays in the scratch)
  for (int ly = 0; ly < th; ++ly) {
    const int py = py0 + ly, oy = H - 1 - py;
    for (int lx = 0; lx < tw; ++lx) {
      const std::uint32_t id = s.id[ly * kTileSize + lx];
      if (id == kNoTri) continue;  // outputs keep their clear values
      const int px = px0 + lx;
      const SetupChunk& ch = chunks[id >> kChunkShift];
      const SetupTri& t = ch.tris[id & (kMaxChunkTris - 1)];
      const DrawBatch& batch = list.batches[t.batch];
      const std::uint32_t shadowed = shadows ? s.shadow_mask[ly * kTileSize + lx] : 0u;
      if (shadows && f.shadow_out != nullptr) f.shadow_out->at(px, oy) = std::uint16_t(shadowed);
      if (want_inst) out.instance.at(px, oy) = batch.instance_id;
      if (want_obj) out.object.at(px, oy) = batch.object_id;
      if (!want_rgb && !want_depth) continue;
      const float fx = float(px), fy = float(py);
      // gl_FragCoord.w is the interpolated 1/w; llvmpipe divides once and multiplies every
      // perspective attribute by the quotient.
      const float inv = 1.0f / eval_plane(t.oow, fx, fy);
      if (want_depth) {
        out.window_depth.at(px, oy) = s.z[ly * kTileSize + lx];
        out.depth.at(px, oy) = inv;
      }
      if (want_rgb) {
        const ShadePlanes& sp = ch.shade[t.shade];
        float attr[kNumAttribs];
        for (int k = 0; k < kNumAttribs; ++k) attr[k] = eval_plane(sp.attr[k], fx, fy) * inv;
        float n[3];
        surface_normal(attr, t.front, n);
        const int q = n_shade++;
        s.sh[0][q] = attr[0];
        s.sh[1][q] = attr[1];
        s.sh[2][q] = attr[2];
        s.sh[3][q] = n[0];
        s.sh[4][q] = n[1];
        s.sh[5][q] = n[2];
        s.sh[6][q] = attr[6];
        s.sh[7][q] = attr[7];
        s.material[q] = std::uint32_t(batch.material);
        s.shadowed[q] = shadowed;
        s.dst[q] = &out.rgb.at(px, oy);
      }
    }
  }
  if (n_shade == 0) return;
  int done = 0;
#if SYNMOV_X86_KERNELS
  if constexpr (kAvx2)
    done = irradiance_avx2(list, s.sh[0], s.sh[1], s.sh[2], s.sh[3], s.sh[4], s.sh[5], n_shade,
                           s.irr[0], s.irr[1], s.irr[2], shadows ? s.shadowed : nullptr);
#endif
  for (int q = done; q < n_shade; ++q) {
    const float p[3] = {s.sh[0][q], s.sh[1][q], s.sh[2][q]};
    const float n[3] = {s.sh[3][q], s.sh[4][q], s.sh[5][q]};
    float irr[3];
    irradiance(list, p, n, irr, shadows ? s.shadowed[q] : 0u);
    for (int c = 0; c < 3; ++c) s.irr[c][q] = irr[c];
  }
  for (int q = 0; q < n_shade; ++q) {
    const float irr[3] = {s.irr[0][q], s.irr[1][q], s.irr[2][q]};
    colour(list, list.materials[s.material[q]], s.sh[6][q], s.sh[7][q], irr, *f.srgb, s.dst[q]);
  }
}

#if SYNMOV_X86_KERNELS
[[gnu::target("avx2,fma")]] void tile_fma(const FrameContext& f, int tile, int tx, int ty,
                                          TileScratch& s) {
  if (f.coverage)
    tile_impl<true, true>(f, tile, tx, ty, s);
  else
    tile_impl<false, true>(f, tile, tx, ty, s);
}

#endif  // SYNMOV_X86_KERNELS

void tile_generic(const FrameContext& f, int tile, int tx, int ty, TileScratch& s) {
  if (f.coverage)
    tile_impl<true, false>(f, tile, tx, ty, s);
  else
    tile_impl<false, false>(f, tile, tx, ty, s);
}

#if SYNMOV_X86_KERNELS
bool cpu_has_fma() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
}
#endif  // SYNMOV_X86_KERNELS

}  // namespace

void process_tile(const FrameContext& frame, int tile, int tx, int ty, TileScratch& scratch) {
#if SYNMOV_X86_KERNELS
  if (frame.use_simd && cpu_has_fma()) {
    tile_fma(frame, tile, tx, ty, scratch);
    return;
  }
#endif
  tile_generic(frame, tile, tx, ty, scratch);
}

}  // namespace synmov::raster
