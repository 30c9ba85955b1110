// Vertex stage, clipping, triangle setup and binning: everything llvmpipe's draw module and
// lp_setup_tri.c / lp_state_setup.c do before a triangle reaches the tile rasterizer. Every
// float operation below mirrors one in Mesa 22.3 in the same order; std::fma appears only where
// Mesa's LLVM IR asks for llvm.fmuladd (which LLVM fuses on FMA hardware). The file is compiled
// with -ffp-contract=off, so nothing else is fused. References: docs/rasterization.md.
#include <algorithm>
#include <cmath>
#include <string>

#include "pipeline.h"

namespace synmov::raster {

void process_vertices(const DrawList& list, std::size_t begin, std::size_t end,
                      std::vector<ClipVertex>& out) {
  // Viewport of glViewport(0, 0, W, H) with glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE) and
  // depth range [0, 1] into an FBO (no y flip): scale (W/2, H/2, 1), translate (W/2, H/2, 0).
  const float sx = float(list.width) * 0.5f, sy = float(list.height) * 0.5f;
  for (std::size_t i = begin; i < end; ++i) {
    const DrawVertex& v = list.vertices[i];
    ClipVertex& o = out[i];
    const float x = v.clip.x, y = v.clip.y, z = v.clip.z, w = v.clip.w;
    o.clip[0] = x;
    o.clip[1] = y;
    o.clip[2] = z;
    o.clip[3] = w;
    // draw_llvm.c generate_clipmask (clip_xy, clip_z, clip_halfz): the comparisons are exact;
    // x + w is one float addition, whose sign is that of the exact sum.
    std::uint32_t m = 0;
    if (x > w) m |= 1u << 0;
    if (0.0f > x + w) m |= 1u << 1;
    if (y > w) m |= 1u << 2;
    if (0.0f > y + w) m |= 1u << 3;
    if (0.0f > z) m |= 1u << 4;
    if (z > w) m |= 1u << 5;
    o.clipmask = m;
    // draw_llvm.c generate_viewport: oow = 1 / w (a division), then
    // win = fmuladd(clip * oow, scale, translate); for z, scale 1 and translate 0 leave
    // clip.z * oow (plus 0, which only turns -0 into +0).
    const float oow = 1.0f / w;
    o.win[0] = std::fma(x * oow, sx, sx);
    o.win[1] = std::fma(y * oow, sy, sy);
    o.win[2] = z * oow + 0.0f;
    o.win[3] = oow;
    o.attr[0] = v.world.x;
    o.attr[1] = v.world.y;
    o.attr[2] = v.world.z;
    o.attr[3] = v.normal.x;
    o.attr[4] = v.normal.y;
    o.attr[5] = v.normal.z;
    o.attr[6] = v.uv.x;
    o.attr[7] = v.uv.y;
    o.attr[8] = v.lightmap.x;
    o.attr[9] = v.lightmap.y;
  }
}

namespace {

// Signed distance of a clip position to frustum plane i, as draw_pipe_clip.c getclipdist's
// dot4(pos, plane) with the planes of draw_context.c (plane 4 is z >= 0 under clip_halfz):
// the products by 0 and +-1 are exact and adding +-0 changes nothing, so one rounding remains.
inline float plane_distance(const float* p, int plane) {
  switch (plane) {
    case 0:
      return -p[0] + p[3];
    case 1:
      return p[0] + p[3];
    case 2:
      return -p[1] + p[3];
    case 3:
      return p[1] + p[3];
    case 4:
      return p[2];
    default:
      return -p[2] + p[3];
  }
}

// draw_pipe_clip.c interp(): dst = out + t * (in - out) for the clip position and every
// perspective attribute (LINTERP), then the C-code viewport transform (no FMA: Mesa's C code is
// built for baseline x86-64 in ISO C mode): win = pos * (1 / w) * scale + translate.
void interp(ClipVertex& dst, float t, const ClipVertex& out, const ClipVertex& in, float sx,
            float sy) {
  for (int k = 0; k < 4; ++k) dst.clip[k] = out.clip[k] + t * (in.clip[k] - out.clip[k]);
  const float oow = 1.0f / dst.clip[3];
  dst.win[0] = dst.clip[0] * oow * sx + sx;
  dst.win[1] = dst.clip[1] * oow * sy + sy;
  dst.win[2] = dst.clip[2] * oow * 1.0f + 0.0f;
  dst.win[3] = oow;
  for (int k = 0; k < kNumAttribs; ++k) dst.attr[k] = out.attr[k] + t * (in.attr[k] - out.attr[k]);
  dst.clipmask = 0;
}

// Most vertices a clipped triangle can have (3 + one per plane) plus the closing copy.
constexpr int kMaxPoly = 3 + 6 + 1;

struct SetupContext {
  const SetupParams& params;
  std::uint32_t batch;
  SetupChunk& chunk;
  int tiles_x;
};

void bin_triangle(SetupContext& ctx, std::uint32_t index) {
  const SetupTri& t = ctx.chunk.tris[index];
  const int tx0 = t.x0 >> kTileOrder, tx1 = t.x1 >> kTileOrder;
  const int ty0 = t.y0 >> kTileOrder, ty1 = t.y1 >> kTileOrder;
  const bool single = tx0 == tx1 && ty0 == ty1;
  for (int ty = ty0; ty <= ty1; ++ty)
    for (int tx = tx0; tx <= tx1; ++tx) {
      if (!single) {
        // Skip tiles wholly outside one edge (as lp_setup_bin_triangle does): the largest edge
        // value over the tile's pixel centres is at one of its corners. Output-neutral.
        const std::int64_t px0 = tx << kTileOrder, px1 = px0 + kTileSize - 1;
        const std::int64_t py0 = ty << kTileOrder, py1 = py0 + kTileSize - 1;
        bool outside = false;
        for (int i = 0; i < 3 && !outside; ++i) {
          const std::int64_t ex = std::max(t.step_x[i] * px0, t.step_x[i] * px1);
          const std::int64_t ey = std::max(t.step_y[i] * py0, t.step_y[i] * py1);
          outside = t.c[i] + ex + ey <= 0;
        }
        if (outside) continue;
      }
      ctx.chunk.bins[std::size_t(ty) * ctx.tiles_x + tx].push_back(index);
    }
}

// lp_state_setup.c emit_coef4 for one attribute given per-vertex values a0, a1, a2.
struct PlaneSetup {
  float x0c, y0c, dx20_ooa, dy20_ooa, dx01_ooa, dy01_ooa;
  Plane plane(float a0, float a1, float a2) const {
    const float da01 = a0 - a1;
    const float da20 = a2 - a0;
    const float dadx = da01 * dy20_ooa - da20 * dy01_ooa;
    const float dady = da20 * dx01_ooa - da01 * dx20_ooa;
    const float attr0 = a0 - (dadx * x0c + dady * y0c);
    return {attr0, dadx, dady};
  }
};

// llvmpipe's triangle_both + do_triangle_ccw + the setup variant (lp_setup_tri.c,
// lp_state_setup.c) for one post-clip triangle.
void setup_one(SetupContext& ctx, const ClipVertex* v0, const ClipVertex* v1,
               const ClipVertex* v2) {
  const SetupParams& p = ctx.params;
  // calc_fixed_position (SSE path): (v - pixel_offset) * FIXED_ONE in float, then cvtps2dq,
  // which rounds half to even. pixel_offset is 0.5 (half_pixel_center).
  // After clipping every window position lies in the viewport (plus float rounding), far
  // inside |X| < 2^21. Only a w so small that 1/w overflows (never produced by lib's clip
  // space, whose w >= near on every clipped vertex) gives a non-finite or huge position;
  // llvmpipe would rasterize garbage there, we drop the triangle.
  constexpr float kMaxFixed = 2097152.0f;  // 2^21, in 1/256 pixel
  float fx[3], fy[3];
  const ClipVertex* vs[3] = {v0, v1, v2};
  for (int i = 0; i < 3; ++i) {
    fx[i] = (vs[i]->win[0] - 0.5f) * float(kFixedOne);
    fy[i] = (vs[i]->win[1] - 0.5f) * float(kFixedOne);
    if (!(std::fabs(fx[i]) < kMaxFixed) || !(std::fabs(fy[i]) < kMaxFixed)) return;
  }
  std::int32_t x[3] = {round_even_small(fx[0]), round_even_small(fx[1]), round_even_small(fx[2])};
  std::int32_t y[3] = {round_even_small(fy[0]), round_even_small(fy[1]), round_even_small(fy[2])};
  const std::int64_t area =
      std::int64_t(x[0] - x[1]) * (y[2] - y[0]) - std::int64_t(x[2] - x[0]) * (y[0] - y[1]);
  if (area == 0) return;
  // llvmpipe rasterizes positive-area ("ccw" in its y-down naming) triangles; a negative one
  // has v0 and v1 swapped (flatshade_first = false). For an FBO the state tracker sets
  // front_ccw = false, so the swapped ones are the front-facing ones: counter-clockwise in GL's
  // y-up window coordinates.
  bool front = false;
  if (area < 0) {
    std::swap(v0, v1);
    std::swap(x[0], x[1]);
    std::swap(y[0], y[1]);
    front = true;
  }
  // Bounding box: x0 inclusive, x1 exclusive of a vertex exactly on a pixel centre; with
  // bottom_edge_rule = 0 (FBO) no y adjustment.
  SetupTri t;
  t.x0 = std::min({x[0], x[1], x[2]}) >> kFixedOrder;
  t.x1 = (std::max({x[0], x[1], x[2]}) - 1) >> kFixedOrder;
  t.y0 = std::min({y[0], y[1], y[2]}) >> kFixedOrder;
  t.y1 = (std::max({y[0], y[1], y[2]}) - 1) >> kFixedOrder;
  if (t.x1 < 0 || t.y1 < 0 || t.x0 > p.width - 1 || t.y0 > p.height - 1) return;
  t.x0 = std::max(t.x0, 0);
  t.y0 = std::max(t.y0, 0);
  t.x1 = std::min(t.x1, p.width - 1);
  t.y1 = std::min(t.y1, p.height - 1);
  if (t.x0 > t.x1 || t.y0 > t.y1) return;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const std::int32_t dcdx = y[i] - y[j];
    const std::int32_t dcdy = x[i] - x[j];
    // Half-edge constant over the 8-bit grid; |x|, |y| < 2^21 so |c| < 2^44.
    std::int64_t c = std::int64_t(dcdx) * x[i] - std::int64_t(dcdy) * y[i];
    // Fill rule (bottom_edge_rule = 0): left edges (dcdx < 0) and, among horizontal edges,
    // those with dcdy > 0 get +1 so that E = 0 counts as inside. In GL's y-up window
    // coordinates these are the left and the bottom edges.
    if (dcdx < 0 || (dcdx == 0 && dcdy > 0)) ++c;
    t.c[i] = c;
    // |dcdx|, |dcdy| < 2^22, so the steps (<< FIXED_ORDER) stay below 2^30.
    t.step_x[i] = -(dcdx * kFixedOne);
    t.step_y[i] = dcdy * kFixedOne;
  }
  // Setup variant (lp_state_setup.c init_args / emit_coef4), from the unsnapped float window
  // positions of the reordered vertices; pixel_center 0.5; no fused operations.
  const float* w0 = v0->win;
  const float* w1 = v1->win;
  const float* w2 = v2->win;
  const float dx01 = w0[0] - w1[0], dy01 = w0[1] - w1[1];
  const float dx20 = w2[0] - w0[0], dy20 = w2[1] - w0[1];
  const float e = dx01 * dy20, f = dy01 * dx20;
  const float ooa = 1.0f / (e - f);
  const PlaneSetup ps{w0[0] - 0.5f, w0[1] - 0.5f, dx20 * ooa, dy20 * ooa, dx01 * ooa, dy01 * ooa};
  t.z = ps.plane(w0[2], w1[2], w2[2]);
  t.batch = ctx.batch;
  t.front = front;
  t.shade = kNoShade;
  t.oow = p.need_oow_plane ? ps.plane(w0[3], w1[3], w2[3]) : Plane{0, 0, 0};
  if (p.need_attr_planes) {
    ShadePlanes sp;
    // apply_perspective_corr: attributes pre-multiplied by the vertex's 1/w.
    for (int k = 0; k < kNumAttribs; ++k)
      sp.attr[k] = ps.plane(v0->attr[k] * w0[3], v1->attr[k] * w1[3], v2->attr[k] * w2[3]);
    t.shade = std::uint32_t(ctx.chunk.shade.size());
    ctx.chunk.shade.push_back(sp);
  }
  SYNMOV_INVARIANT(ctx.chunk.tris.size() < kMaxChunkTris, "chunk_triangles_fit_id");
  ctx.chunk.tris.push_back(t);
  bin_triangle(ctx, std::uint32_t(ctx.chunk.tris.size() - 1));
}

// draw_pipe_clip.c do_clip_tri + emit_poly for a triangle with some vertex outside.
void clip_and_setup(SetupContext& ctx, const ClipVertex* v0, const ClipVertex* v1,
                    const ClipVertex* v2, std::uint32_t clipmask) {
  const float sx = float(ctx.params.width) * 0.5f, sy = float(ctx.params.height) * 0.5f;
  const bool reciprocal = ctx.params.clip_interpolation == ClipInterpolation::kReciprocal;
  ClipVertex tmp[2 * kMaxPoly];
  int ntmp = 0;
  const ClipVertex* a[kMaxPoly + 1];
  const ClipVertex* b[kMaxPoly + 1];
  const ClipVertex** in = a;
  const ClipVertex** out = b;
  in[0] = v0;
  in[1] = v1;
  in[2] = v2;
  int n = 3;
  while (clipmask && n >= 3) {
    const int plane = __builtin_ctz(clipmask);
    clipmask &= clipmask - 1;
    const ClipVertex* prev = in[0];
    float dp_prev = plane_distance(prev->clip, plane);
    if (!std::isfinite(dp_prev)) return;
    in[n] = in[0];
    int outcount = 0;
    for (int i = 1; i <= n; ++i) {
      const ClipVertex* vert = in[i];
      const float dp = plane_distance(vert->clip, plane);
      if (!std::isfinite(dp)) return;
      bool different_sign;
      if (dp_prev >= 0.0f) {
        out[outcount++] = prev;
        different_sign = dp < 0.0f;
      } else {
        different_sign = !(dp < 0.0f);
      }
      if (different_sign) {
        SYNMOV_INVARIANT(ntmp < 2 * kMaxPoly && outcount < kMaxPoly, "clip_polygon_capacity");
        ClipVertex& nv = tmp[ntmp++];
        if (!reciprocal) {
          const float denom = dp - dp_prev;
          if (dp < 0.0f) {  // going out
            if (-dp < dp_prev)
              interp(nv, dp / denom, *vert, *prev, sx, sy);
            else
              interp(nv, -dp_prev / denom, *prev, *vert, sx, sy);
          } else {  // coming back in
            if (-dp_prev < dp)
              interp(nv, -dp_prev / denom, *prev, *vert, sx, sy);
            else
              interp(nv, dp / denom, *vert, *prev, sx, sy);
          }
        } else {
          const float denom_rcp = 1.0f / (dp - dp_prev);
          if (dp < 0.0f) {
            const float t = dp * denom_rcp;
            if (t < 0.5f)
              interp(nv, t, *vert, *prev, sx, sy);
            else
              interp(nv, -dp_prev * denom_rcp, *prev, *vert, sx, sy);
          } else {
            const float t = -dp_prev * denom_rcp;
            if (t < 0.5f)
              interp(nv, t, *prev, *vert, sx, sy);
            else
              interp(nv, dp * denom_rcp, *vert, *prev, sx, sy);
          }
        }
        out[outcount++] = &nv;
      }
      prev = vert;
      dp_prev = dp;
    }
    std::swap(in, out);
    n = outcount;
  }
  // emit_poly with flatshade_first = false: triangles (v[i-1], v[i], v[0]).
  for (int i = 2; i < n; ++i) setup_one(ctx, in[i - 1], in[i], in[0]);
}

}  // namespace

void setup_triangles(const DrawList& list, const std::vector<ClipVertex>& verts,
                     const std::vector<TriRef>& tri_refs, std::size_t tri_begin,
                     std::size_t tri_end, const SetupParams& params, SetupChunk& chunk) {
  const int tiles_x = (params.width + kTileSize - 1) / kTileSize;
  const int tiles_y = (params.height + kTileSize - 1) / kTileSize;
  chunk.tris.clear();
  chunk.shade.clear();
  // Keep the bins' capacity from frame to frame.
  chunk.bins.resize(std::size_t(tiles_x) * tiles_y);
  for (std::vector<std::uint32_t>& bin : chunk.bins) bin.clear();
  for (std::size_t tri = tri_begin; tri < tri_end; ++tri) {
    const TriRef ref = tri_refs[tri];
    SetupContext ctx{params, ref.batch, chunk, tiles_x};
    const std::uint32_t* idx = &list.indices[ref.first_index];
    const ClipVertex* v0 = &verts[idx[0]];
    const ClipVertex* v1 = &verts[idx[1]];
    const ClipVertex* v2 = &verts[idx[2]];
    const std::uint32_t any = v0->clipmask | v1->clipmask | v2->clipmask;
    if (any == 0)
      setup_one(ctx, v0, v1, v2);
    else if ((v0->clipmask & v1->clipmask & v2->clipmask) == 0)
      clip_and_setup(ctx, v0, v1, v2, any);
    // else: wholly outside one plane, dropped.
  }
}

}  // namespace synmov::raster
