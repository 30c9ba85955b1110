// Frame orchestration: vertex stage, setup/binning in contiguous chunks of the submission order
// (one per worker, concatenated in order, so the bins do not depend on the worker count), then
// tiles, each rasterized and resolved by exactly one worker. Workers of the renderer's pool
// (synmov/base/parallel.h) take tiles from a shared counter; which worker takes a tile never
// changes what is written there.
#include <algorithm>
#include <limits>
#include <mutex>

#include "pipeline.h"

namespace synmov {

namespace raster {
namespace {

struct Frame {
  std::vector<ClipVertex> verts;
  std::vector<TriRef> tris;
  std::vector<SetupChunk> chunks;
};

// Vertex stage and setup/binning for the whole list with `threads` workers.
void prepare(const DrawList& list, int threads, const SetupParams& params, ThreadPool& pool,
             Frame& frame) {
  frame.verts.resize(list.vertices.size());
  frame.tris.clear();
  for (std::size_t b = 0; b < list.batches.size(); ++b) {
    const DrawBatch& batch = list.batches[b];
    for (std::uint32_t i = 0; i < batch.index_count; i += 3)
      frame.tris.push_back({batch.first_index + i, std::uint32_t(b)});
  }
  // Enough chunks that none holds kMaxChunkTris triangles after clipping (the packed pixel id's
  // limit): a clipped triangle becomes at most 7, so at most kMaxChunkTris / 8 inputs a chunk.
  const std::size_t n_tris = frame.tris.size();
  constexpr std::size_t kMaxChunks = 128;  // < 2^(32 - kChunkShift)
  const std::size_t n_chunks = std::min(
      kMaxChunks,
      std::max<std::size_t>(threads, (n_tris + kMaxChunkTris / 8 - 1) / (kMaxChunkTris / 8)));
  if (n_tris > n_chunks * (kMaxChunkTris / 8))
    throw Error("draw list: " + std::to_string(n_tris) + " triangles exceed the renderer's " +
                std::to_string(n_chunks * (kMaxChunkTris / 8)) + "-triangle limit");
  SYNMOV_INVARIANT(n_chunks < (std::size_t(1) << (32 - kChunkShift)), "chunk_count_fits_id");
  frame.chunks.resize(n_chunks);
  const std::size_t n_verts = list.vertices.size();
  // Each vertex, and each setup chunk, is written by the one worker that takes it.
  pool.run(threads, n_verts,
           [&](std::size_t b, std::size_t e, int) { process_vertices(list, b, e, frame.verts); });
  pool.run(
      threads, n_chunks,
      [&](std::size_t b, std::size_t e, int) {
        for (std::size_t c = b; c < e; ++c)
          setup_triangles(list, frame.verts, frame.tris, n_tris * c / n_chunks,
                          n_tris * (c + 1) / n_chunks, params, frame.chunks[c]);
      },
      1);
}

// `scratch` holds one TileScratch per worker; it only grows, and is kept from frame to frame
// (its contents are rewritten by every tile before they are read).
void run_tiles(const FrameContext& ctx, int width, int height, int threads, ThreadPool& pool,
               std::vector<TileScratch>& scratch) {
  const int tiles_x = (width + kTileSize - 1) / kTileSize;
  const int tiles_y = (height + kTileSize - 1) / kTileSize;
  const int n_tiles = tiles_x * tiles_y;
  if (scratch.size() < std::size_t(std::min(threads, n_tiles)))
    scratch.resize(std::size_t(std::min(threads, n_tiles)));
  // One tile a chunk: tiles differ widely in cost, so workers balance by taking them singly.
  pool.run(
      threads, std::size_t(n_tiles),
      [&](std::size_t b, std::size_t e, int w) {
        for (int tile = int(b); tile < int(e); ++tile)
          process_tile(ctx, tile, tile % tiles_x, tile / tiles_x, scratch[w]);
      },
      1);
}

void check_threads(int threads) {
  if (threads < 1)
    throw Error("render options: threads = " + std::to_string(threads) + " (must be >= 1)");
}

class SoftwareRenderer final : public Renderer {
 public:
  explicit SoftwareRenderer(const SoftwareRasterConfig& config) : config_(config) {}
  std::string_view name() const override { return kSoftwareRendererName; }

  FrameBuffers render(const DrawList& list, const RenderOptions& options) override {
    check_threads(options.threads);
    validate_draw_list(list);
    const ChannelMask requested = options.channels;
    // The shadow channels are derived from the shading's by-products (lost, darkened), metric
    // depth (shadow instance) and instance ids (labels); those are rendered internally when
    // needed.
    const bool want_shadow_channels = (requested & (kChannelShadow | kChannelLabels)) != 0;
    // No shadow work at all unless RGB or a shadow channel needs it.
    const bool shadow_work = list.shadows != nullptr && !list.shadows->volumes.batches.empty() &&
                             (requested & (kChannelRgb | kChannelShadow | kChannelLabels)) != 0;
    if (list.shadows != nullptr) {
      validate_draw_list(list.shadows->volumes);
      if (list.shadows->volumes.width != list.width || list.shadows->volumes.height != list.height)
        throw Error("draw list: shadow volumes are for a " +
                    std::to_string(list.shadows->volumes.width) + "x" +
                    std::to_string(list.shadows->volumes.height) + " frame, the list is " +
                    std::to_string(list.width) + "x" + std::to_string(list.height));
    }
    ChannelMask ch = requested;
    // Shadow ids and the shadow label's light share need the surface point (metric depth).
    if (requested & (kChannelShadow | kChannelLabels)) ch |= kChannelDepth;
    if (requested & kChannelLabels) ch |= kChannelInstance;
    FrameBuffers fb;
    if ((ch & (kChannelRgb | kChannelDepth | kChannelInstance | kChannelObject)) == 0) return fb;
    const int W = list.width, H = list.height;
    if (ch & kChannelRgb) fb.rgb = Image<std::uint8_t>(W, H, 3, 0);
    if (ch & kChannelDepth) {
      fb.depth = Image<float>(W, H, 1, std::numeric_limits<float>::infinity());
      fb.window_depth = Image<std::uint32_t>(W, H, 1, 0xffffffu);
    }
    if (ch & kChannelInstance) fb.instance = Image<std::uint16_t>(W, H, 1, 0);
    if (ch & kChannelObject) fb.object = Image<std::uint16_t>(W, H, 1, 0);
    // The shadow channels are made of the shading's by-products (lost, darkened), so shading
    // runs for them (where the stencil mask is set) even when RGB is not requested.
    const bool shade_by_products = want_shadow_channels && shadow_work;
    SetupParams params;
    params.width = W;
    params.height = H;
    params.need_oow_plane = (ch & (kChannelRgb | kChannelDepth)) != 0 || shade_by_products;
    params.need_attr_planes = (ch & kChannelRgb) != 0 || shade_by_products;
    params.clip_interpolation = config_.clip_interpolation;
    // One frame at a time per renderer object; scratch memory is reused between frames.
    std::lock_guard<std::mutex> lock(mutex_);
    prepare(list, options.threads, params, pool_, frame_);
    FrameContext ctx;
    ctx.list = &list;
    ctx.chunks = &frame_.chunks;
    ctx.channels = ch;
    ctx.out = &fb;
    ctx.srgb = &srgb_tables();
    ctx.use_simd = config_.use_simd;
    Image<std::uint16_t> mask;
    if (shadow_work || want_shadow_channels) mask = Image<std::uint16_t>(W, H, 1, 0);
    ShadowShading shading;
    if (want_shadow_channels) {
      shading.lost = Image<std::uint16_t>(W, H, 1, 0);
      shading.darkened = Image<std::uint8_t>(W, H, 1, 0);
    }
    if (shadow_work) {
      SetupParams vp;
      vp.width = W;
      vp.height = H;
      vp.clip_interpolation = config_.clip_interpolation;
      prepare(list.shadows->volumes, options.threads, vp, pool_, shadow_frame_);
      ctx.shadow_chunks = &shadow_frame_.chunks;
      ctx.light_of_batch = &list.shadows->light_of_batch;
      ctx.shadow_out = &mask;
      if (want_shadow_channels) ctx.shading_out = &shading;
    }
    run_tiles(ctx, W, H, options.threads, pool_, scratch_);
    if (want_shadow_channels)
      finish_shadow_channels(list, options, fb.depth, fb.instance, shading, fb);
    if (requested & kChannelShadow) fb.shadow_stencil = std::move(mask);
    // Drop what was only rendered for the shadow channels.
    if (!(requested & kChannelDepth)) {
      fb.depth = {};
      fb.window_depth = {};
    }
    if (!(requested & kChannelInstance)) fb.instance = {};
    return fb;
  }

 private:
  SoftwareRasterConfig config_;
  // Guards the scratch below and the pool (one frame at a time per renderer object).
  std::mutex mutex_;
  ThreadPool pool_;
  Frame frame_;
  Frame shadow_frame_;
  std::vector<TileScratch> scratch_;
};

}  // namespace
}  // namespace raster

std::unique_ptr<Renderer> make_software_renderer() {
  return make_software_renderer({});
}

std::unique_ptr<Renderer> make_software_renderer(const SoftwareRasterConfig& config) {
  return std::make_unique<raster::SoftwareRenderer>(config);
}

Image<std::uint16_t> rasterize_coverage(const DrawList& list, int threads,
                                        const SoftwareRasterConfig& config) {
  raster::check_threads(threads);
  validate_draw_list(list);
  raster::SetupParams params;
  params.width = list.width;
  params.height = list.height;
  params.clip_interpolation = config.clip_interpolation;
  raster::Frame frame;
  ThreadPool pool;
  raster::prepare(list, threads, params, pool, frame);
  Image<std::uint16_t> counts(list.width, list.height, 1, 0);
  raster::FrameContext ctx;
  ctx.list = &list;
  ctx.chunks = &frame.chunks;
  ctx.coverage = true;
  ctx.coverage_out = &counts;
  ctx.use_simd = config.use_simd;
  std::vector<raster::TileScratch> scratch;
  raster::run_tiles(ctx, list.width, list.height, threads, pool, scratch);
  return counts;
}

}  // namespace synmov
