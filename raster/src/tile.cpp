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

// The baked light of queued pixel q of a batch with a chart (docs/shading.md, "baked light of
// the batch"): V[l] for the list's lights l < n_baked into s.vis[l][q], the lights with V != 0
// into s.active[q] and E into s.indirect[.][q]. `lm` is the interpolated lightmap coordinate
// (chart texels).
[[gnu::always_inline]] inline void chart_light(const DrawList& list, const DrawBatch& batch,
                                               const float* lm, int n_baked, TileScratch& s,
                                               int q) {
  const LightmapChart& chart = (*list.charts)[batch.chart];
  const int W = chart.width, H = chart.height;
  // Bilinear between texel centres, clamped at the chart's edge; a NaN coordinate becomes 0.
  float sx = lm[0] - 0.5f, ty = lm[1] - 0.5f;
  sx = sx > 0.0f ? sx : 0.0f;
  sx = sx < float(W - 1) ? sx : float(W - 1);
  ty = ty > 0.0f ? ty : 0.0f;
  ty = ty < float(H - 1) ? ty : float(H - 1);
  const float fi = std::floor(sx), fj = std::floor(ty);
  const int i0 = int(fi), j0 = int(fj);
  const float fs = sx - fi, ft = ty - fj;
  const int i1 = std::min(i0 + 1, W - 1), j1 = std::min(j0 + 1, H - 1);
  const float w00 = (1.0f - fs) * (1.0f - ft), w10 = fs * (1.0f - ft);
  const float w01 = (1.0f - fs) * ft, w11 = fs * ft;
  const std::size_t t00 = std::size_t(j0) * W + i0, t10 = std::size_t(j0) * W + i1;
  const std::size_t t01 = std::size_t(j1) * W + i0, t11 = std::size_t(j1) * W + i1;
  const std::uint32_t b00 = chart.visible[t00], b10 = chart.visible[t10];
  const std::uint32_t b01 = chart.visible[t01], b11 = chart.visible[t11];
  std::uint32_t active = 0;
  for (int l = 0; l < n_baked; ++l) {
    const float v = ((float((b00 >> l) & 1u) * w00 + float((b10 >> l) & 1u) * w10) +
                     float((b01 >> l) & 1u) * w01) +
                    float((b11 >> l) & 1u) * w11;
    s.vis[l][q] = v;
    active |= std::uint32_t(v != 0.0f) << l;
  }
  const glm::vec3 &I00 = chart.indirect[t00], &I10 = chart.indirect[t10];
  const glm::vec3 &I01 = chart.indirect[t01], &I11 = chart.indirect[t11];
  for (int c = 0; c < 3; ++c)
    s.indirect[c][q] = ((I00[c] * w00 + I10[c] * w10) + I01[c] * w01) + I11[c] * w11;
  s.active[q] = active;
}

// Lights l < n_baked with a non-zero light factor: the active mask of every pixel of a batch
// without a chart.
inline std::uint32_t factor_active(const DrawBatch& batch, int n_baked) {
  std::uint32_t active = 0;
  for (int l = 0; l < n_baked; ++l) active |= std::uint32_t(batch.light_factor[l] != 0.0f) << l;
  return active;
}

// Queued pixels of batches without a chart carry only their batch (their V and E are the
// batch's); this writes those values into the rows of pixels [q0, q1) for the loops that read
// them per pixel.
inline void fill_factor_rows(const DrawList& list, int n_baked, int q0, int q1, TileScratch& s) {
  for (int q = q0; q < q1; ++q) {
    const DrawBatch& batch = list.batches[s.batch[q]];
    if (batch.chart >= 0) continue;
    for (int l = 0; l < n_baked; ++l) s.vis[l][q] = batch.light_factor[l];
    for (int c = 0; c < 3; ++c) s.indirect[c][q] = batch.indirect[c];
  }
}

// The light loop of docs/shading.md for queued pixel q (world position p, unit normal n facing
// the viewer, `shadowed` its stencil mask): irr (lights in the pixel's shadow left out), and,
// when kByProducts, full (every light) and lost. A light l < kMaxBakedLights with V[l] = 0
// (bit l of s.active[q] clear) adds exactly 0 and is skipped.
template <bool kByProducts>
[[gnu::always_inline]] inline void irradiance(const DrawList& list, const float* p, const float* n,
                                              const TileScratch& s, int q, std::uint32_t shadowed,
                                              float* irr, float* full, std::uint32_t& lost) {
  for (int c = 0; c < 3; ++c) {
    full[c] = list.ambient[c] + s.indirect[c][q];
    irr[c] = full[c];
  }
  lost = 0;
  const std::uint32_t active = s.active[q];
  for (std::size_t li = 0; li < list.lights.size(); ++li) {
    const bool baked = li < std::size_t(kMaxBakedLights);
    if (baked && ((active >> li) & 1u) == 0) continue;
    const ShadingLight& l = list.lights[li];
    const float to_light[3] = {l.position.x - p[0], l.position.y - p[1], l.position.z - p[2]};
    const float d = std::sqrt(dot3(to_light, to_light));
    const float L[3] = {to_light[0] / d, to_light[1] / d, to_light[2] / d};
    const float cosine = std::max(0.0f, dot3(n, L));
    const float denom = l.attenuation.x + l.attenuation.y * d + l.attenuation.z * (d * d);
    const float r2 = (d * d) * l.inv_radius2;
    const float f = std::max(0.0f, 1.0f - r2 * r2);
    const float k = ((cosine / denom) * (f * f)) * (baked ? s.vis[li][q] : 1.0f);
    const float cl[3] = {l.intensity.x * k, l.intensity.y * k, l.intensity.z * k};
    if (kByProducts)
      for (int c = 0; c < 3; ++c) full[c] += cl[c];
    if (baked && ((shadowed >> li) & 1u)) {
      if (kByProducts && (cl[0] > 0.0f || cl[1] > 0.0f || cl[2] > 0.0f)) lost |= 1u << li;
    } else {
      for (int c = 0; c < 3; ++c) irr[c] += cl[c];
    }
  }
}

#if SYNMOV_X86_KERNELS
// The same as irradiance() for queued pixels [0, count), 8 at a time (structure of arrays in
// the scratch; `shadowed` per pixel, or null for none), lane by lane the same IEEE operations in
// the same order, so the same bits: (x*x + y*y) + z*z, sqrtps, divps, max(dot, 0) (maxps returns
// the second operand, 0, for a NaN as std::max(0, NaN) does), (c + l*d) + q*(d*d), the window
// max(1 - r2*r2, 0) likewise, k = ((cosine / denom) * (f*f)) * V. A lane that leaves a light out
// (V = 0, or in its shadow for irr) keeps its previous sum, as the scalar loop's `continue`
// does; a light no lane of the 8 needs is skipped. Writes s.irr (and with kByProducts s.full,
// s.lost). Returns how many pixels it did (a multiple of 8).
template <bool kByProducts>
[[gnu::target("avx2,fma")]] inline int irradiance_avx2(const DrawList& list, TileScratch& s,
                                                       int count, const std::uint32_t* shadowed) {
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  const std::size_t n_lights = list.lights.size();
  const int n_baked = int(std::min<std::size_t>(n_lights, kMaxBakedLights));
  const float* px = s.sh[0];
  const float* py = s.sh[1];
  const float* pz = s.sh[2];
  const float* nx = s.sh[3];
  const float* ny = s.sh[4];
  const float* nz = s.sh[5];
  int k = 0;
  for (; k + 8 <= count; k += 8) {
    const __m256 Px = _mm256_loadu_ps(px + k), Py = _mm256_loadu_ps(py + k),
                 Pz = _mm256_loadu_ps(pz + k);
    const __m256 Nx = _mm256_loadu_ps(nx + k), Ny = _mm256_loadu_ps(ny + k),
                 Nz = _mm256_loadu_ps(nz + k);
    // Eight pixels of one batch without a chart (the common case) share its V and E, which are
    // then broadcast; otherwise the rows hold them per pixel.
    const DrawBatch& b0 = list.batches[s.batch[k]];
    bool uniform = b0.chart < 0;
    for (int i = 1; i < 8; ++i) uniform &= s.batch[k + i] == s.batch[k];
    if (!uniform) fill_factor_rows(list, n_baked, k, k + 8, s);
    const __m256 Er = uniform ? _mm256_set1_ps(b0.indirect.x) : _mm256_loadu_ps(s.indirect[0] + k);
    const __m256 Eg = uniform ? _mm256_set1_ps(b0.indirect.y) : _mm256_loadu_ps(s.indirect[1] + k);
    const __m256 Eb = uniform ? _mm256_set1_ps(b0.indirect.z) : _mm256_loadu_ps(s.indirect[2] + k);
    __m256 fr = _mm256_add_ps(_mm256_set1_ps(list.ambient.x), Er);
    __m256 fg = _mm256_add_ps(_mm256_set1_ps(list.ambient.y), Eg);
    __m256 fb = _mm256_add_ps(_mm256_set1_ps(list.ambient.z), Eb);
    __m256 r = fr, g = fg, b = fb;
    __m256i lost = _mm256_setzero_si256();
    const __m256i bits = shadowed != nullptr
                             ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(shadowed + k))
                             : _mm256_setzero_si256();
    const __m256i act = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s.active + k));
    // Lights some lane needs; lights every lane needs and none has in its shadow add
    // without blends (the same sums: every lane takes the addition).
    std::uint32_t any_active = 0, all_active = ~0u, any_shadowed = 0;
    for (int i = 0; i < 8; ++i) {
      any_active |= s.active[k + i];
      all_active &= s.active[k + i];
      if (shadowed != nullptr) any_shadowed |= shadowed[k + i];
    }
    const std::uint32_t plain = all_active & ~any_shadowed;
    for (std::size_t li = 0; li < n_lights; ++li) {
      const bool baked = li < std::size_t(kMaxBakedLights);
      if (baked && ((any_active >> li) & 1u) == 0) continue;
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
      const __m256 d2 = _mm256_mul_ps(d, d);
      const __m256 denom =
          _mm256_add_ps(_mm256_add_ps(_mm256_set1_ps(l.attenuation.x),
                                      _mm256_mul_ps(_mm256_set1_ps(l.attenuation.y), d)),
                        _mm256_mul_ps(_mm256_set1_ps(l.attenuation.z), d2));
      const __m256 r2 = _mm256_mul_ps(d2, _mm256_set1_ps(l.inv_radius2));
      const __m256 f = _mm256_max_ps(_mm256_sub_ps(one, _mm256_mul_ps(r2, r2)), zero);
      __m256 q = _mm256_mul_ps(_mm256_div_ps(cosine, denom), _mm256_mul_ps(f, f));
      q = _mm256_mul_ps(q, !baked    ? one
                           : uniform ? _mm256_set1_ps(b0.light_factor[li])
                                     : _mm256_loadu_ps(s.vis[li] + k));
      const __m256 cr = _mm256_mul_ps(_mm256_set1_ps(l.intensity.x), q);
      const __m256 cg = _mm256_mul_ps(_mm256_set1_ps(l.intensity.y), q);
      const __m256 cb = _mm256_mul_ps(_mm256_set1_ps(l.intensity.z), q);
      const __m256 r1 = _mm256_add_ps(r, cr), g1 = _mm256_add_ps(g, cg), b1 = _mm256_add_ps(b, cb);
      if (baked && ((plain >> li) & 1u) == 0) {
        // on: lanes with V != 0; off: lanes in the light's shadow (irr keeps the old sums).
        const __m256i bit = _mm256_set1_epi32(int(1u << li));
        const __m256i on_i = _mm256_cmpeq_epi32(_mm256_and_si256(act, bit), bit);
        const __m256i off_i = _mm256_cmpeq_epi32(_mm256_and_si256(bits, bit), bit);
        const __m256 on = _mm256_castsi256_ps(on_i);
        const __m256 add = _mm256_castsi256_ps(_mm256_andnot_si256(off_i, on_i));
        r = _mm256_blendv_ps(r, r1, add);
        g = _mm256_blendv_ps(g, g1, add);
        b = _mm256_blendv_ps(b, b1, add);
        if (kByProducts) {
          fr = _mm256_blendv_ps(fr, _mm256_add_ps(fr, cr), on);
          fg = _mm256_blendv_ps(fg, _mm256_add_ps(fg, cg), on);
          fb = _mm256_blendv_ps(fb, _mm256_add_ps(fb, cb), on);
          const __m256 pos = _mm256_or_ps(_mm256_or_ps(_mm256_cmp_ps(cr, zero, _CMP_GT_OQ),
                                                       _mm256_cmp_ps(cg, zero, _CMP_GT_OQ)),
                                          _mm256_cmp_ps(cb, zero, _CMP_GT_OQ));
          const __m256i hit =
              _mm256_and_si256(_mm256_and_si256(on_i, off_i), _mm256_castps_si256(pos));
          lost = _mm256_or_si256(lost, _mm256_and_si256(hit, bit));
        }
      } else {  // every lane adds (lights from kMaxBakedLights on are never masked)
        r = r1;
        g = g1;
        b = b1;
        if (kByProducts) {
          fr = _mm256_add_ps(fr, cr);
          fg = _mm256_add_ps(fg, cg);
          fb = _mm256_add_ps(fb, cb);
        }
      }
    }
    _mm256_storeu_ps(s.irr[0] + k, r);
    _mm256_storeu_ps(s.irr[1] + k, g);
    _mm256_storeu_ps(s.irr[2] + k, b);
    if (kByProducts) {
      _mm256_storeu_ps(s.full[0] + k, fr);
      _mm256_storeu_ps(s.full[1] + k, fg);
      _mm256_storeu_ps(s.full[2] + k, fb);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(s.lost + k), lost);
    }
  }
  return k;
}
#endif  // SYNMOV_X86_KERNELS

// albedo (times the nearest texel, repeat wrap) of material m at uv (u, v).
[[gnu::always_inline]] inline void albedo_at(const DrawList& list, const Material& m, float u,
                                             float v, const SrgbTables& srgb, float* albedo) {
  albedo[0] = m.albedo.x;
  albedo[1] = m.albedo.y;
  albedo[2] = m.albedo.z;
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
}

// clamp(albedo * irr, 0, 1) per channel.
[[gnu::always_inline]] inline void clamped_colour(const float* albedo, const float* irr, float* c) {
  for (int k = 0; k < 3; ++k) {
    const float x = albedo[k] * irr[k];
    c[k] = std::min(std::max(x, 0.0f), 1.0f);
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
  // The shadow by-products exist only where the stencil mask is non-zero (docs/shading.md), so
  // without RGB only those pixels need shading; elsewhere lost and darkened stay 0.
  ShadowShading* const by_products = shadows ? f.shading_out : nullptr;
  const int n_baked = int(std::min<std::size_t>(list.lights.size(), kMaxBakedLights));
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
      if (want_depth) {
        // gl_FragCoord.w is the interpolated 1/w: metric depth is its reciprocal.
        out.window_depth.at(px, oy) = s.z[ly * kTileSize + lx];
        out.depth.at(px, oy) = 1.0f / eval_plane(t.oow, float(px), float(py));
      }
      if (want_rgb || (by_products != nullptr && shadowed != 0)) {
        // Queued; its attributes are evaluated below, in a loop of their own so that this
        // one (all a depth or id frame does) stays small.
        const int q = n_shade++;
        s.local[q] = std::uint32_t(ly * kTileSize + lx);
        s.shadowed[q] = shadowed;
        s.pixel[q] = std::uint32_t(oy) * std::uint32_t(W) + std::uint32_t(px);
      }
    }
  }
  if (n_shade == 0) return;
  std::uint32_t factor_batch = kNoShade, factor_mask = 0;  // active mask of the last batch
  for (int q = 0; q < n_shade; ++q) {
    const int i = int(s.local[q]);
    const int px = px0 + (i & (kTileSize - 1)), py = py0 + (i >> kTileOrder);
    const std::uint32_t id = s.id[i];
    const SetupChunk& ch = chunks[id >> kChunkShift];
    const SetupTri& t = ch.tris[id & (kMaxChunkTris - 1)];
    const DrawBatch& batch = list.batches[t.batch];
    const float fx = float(px), fy = float(py);
    // llvmpipe divides once and multiplies every perspective attribute by the quotient (the
    // same float as the metric depth above).
    const float inv = 1.0f / eval_plane(t.oow, fx, fy);
    const ShadePlanes& sp = ch.shade[t.shade];
    // The lightmap coordinate (attributes 8, 9) is read only for batches with a chart.
    float attr[kNumAttribs];
    const int n_attr = batch.chart >= 0 ? kNumAttribs : 8;
    for (int k = 0; k < n_attr; ++k) attr[k] = eval_plane(sp.attr[k], fx, fy) * inv;
    float n[3];
    surface_normal(attr, t.front, n);
    s.sh[0][q] = attr[0];
    s.sh[1][q] = attr[1];
    s.sh[2][q] = attr[2];
    s.sh[3][q] = n[0];
    s.sh[4][q] = n[1];
    s.sh[5][q] = n[2];
    s.sh[6][q] = attr[6];
    s.sh[7][q] = attr[7];
    if (batch.chart >= 0) {
      chart_light(list, batch, &attr[8], n_baked, s, q);
    } else {
      if (t.batch != factor_batch) {
        factor_batch = t.batch;
        factor_mask = factor_active(batch, n_baked);
      }
      s.active[q] = factor_mask;
    }
    s.batch[q] = t.batch;
    s.material[q] = std::uint32_t(batch.material);
  }
  int done = 0;
#if SYNMOV_X86_KERNELS
  if constexpr (kAvx2) {
    const std::uint32_t* sh = shadows ? s.shadowed : nullptr;
    done = by_products != nullptr ? irradiance_avx2<true>(list, s, n_shade, sh)
                                  : irradiance_avx2<false>(list, s, n_shade, sh);
  }
#endif
  fill_factor_rows(list, n_baked, done, n_shade, s);
  for (int q = done; q < n_shade; ++q) {
    const float p[3] = {s.sh[0][q], s.sh[1][q], s.sh[2][q]};
    const float n[3] = {s.sh[3][q], s.sh[4][q], s.sh[5][q]};
    const std::uint32_t shadowed = shadows ? s.shadowed[q] : 0u;
    float irr[3], full[3];
    std::uint32_t lost;
    if (by_products != nullptr)
      irradiance<true>(list, p, n, s, q, shadowed, irr, full, lost);
    else
      irradiance<false>(list, p, n, s, q, shadowed, irr, full, lost);
    for (int c = 0; c < 3; ++c) {
      s.irr[c][q] = irr[c];
      s.full[c][q] = full[c];
    }
    s.lost[q] = lost;
  }
  const SrgbTables& srgb = *f.srgb;
  for (int q = 0; q < n_shade; ++q) {
    float albedo[3], c[3];
    albedo_at(list, list.materials[s.material[q]], s.sh[6][q], s.sh[7][q], srgb, albedo);
    const float irr[3] = {s.irr[0][q], s.irr[1][q], s.irr[2][q]};
    clamped_colour(albedo, irr, c);
    const std::uint32_t pix = s.pixel[q];
    if (want_rgb)
      for (int k = 0; k < 3; ++k) out.rgb.pixels[std::size_t(pix) * 3 + k] = srgb.encode(c[k]);
    if (by_products != nullptr && s.shadowed[q] != 0) {
      // Darker than the same pixel with nobody there by at least 1 - kShadowKeepShare.
      const float full[3] = {s.full[0][q], s.full[1][q], s.full[2][q]};
      float cf[3];
      clamped_colour(albedo, full, cf);
      const float sf = (cf[0] + cf[1]) + cf[2], sc = (c[0] + c[1]) + c[2];
      const std::uint32_t lost = s.lost[q];
      by_products->lost.pixels[pix] = std::uint16_t(lost);
      by_products->darkened.pixels[pix] =
          std::uint8_t(lost != 0 && sf > 0.0f && sc <= kShadowKeepShare * sf);
    }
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
