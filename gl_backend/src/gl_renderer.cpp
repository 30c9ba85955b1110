// OSMesa/llvmpipe renderer. One GL context per renderer, made current on the calling thread for
// the duration of a render (a mutex serialises renders of one renderer). Geometry goes into an
// FBO, never the OSMesa window buffer, so the y-up orientation, formats and clear values are
// all ours. docs/gl-backend.md describes the state and the read-back formats.
#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "gl_api.h"
#include "shaders.h"
#include "synmov/gl_backend.h"

namespace synmov {

namespace {

// Set once any GL renderer in this process has created an OSMesa context: from then on
// llvmpipe's screen (and its thread count) is fixed for the life of the process.
std::atomic<bool> g_context_created{false};
std::mutex g_create_mutex;

// Byte at the start of each encode bucket (see encode_srgb8 in shaders.cpp), packed four to a
// uint32, after checking that each bucket holds at most one threshold (so one comparison
// finishes the encode) and that values below kSrgbZeroBelow encode to 0.
std::vector<std::uint32_t> srgb8_buckets(const std::vector<float>& thresholds) {
  SYNMOV_INVARIANT(thresholds[1] > gl::kSrgbZeroBelow, "srgb_zero_below_encodes_to_0");
  std::uint32_t first;
  std::memcpy(&first, &gl::kSrgbZeroBelow, sizeof first);
  std::vector<std::uint32_t> packed(gl::kSrgbBuckets / 4, 0);
  for (int b = 0; b < gl::kSrgbBuckets; ++b) {
    const std::uint32_t lo_bits = first + (std::uint32_t(b) << 15);
    const std::uint32_t hi_bits = lo_bits + (1u << 15) - 1;  // last pattern in the bucket
    float lo, hi;
    std::memcpy(&lo, &lo_bits, sizeof lo);
    std::memcpy(&hi, &hi_bits, sizeof hi);
    const std::uint8_t k = linear_to_srgb8(lo);
    SYNMOV_INVARIANT(linear_to_srgb8(hi) <= k + 1, "srgb_bucket_holds_one_threshold");
    SYNMOV_INVARIANT(
        k == 255 || linear_to_srgb8(hi) == k || (thresholds[k + 1] > lo && thresholds[k + 1] <= hi),
        "srgb_bucket_threshold_inside");
    packed[b / 4] |= std::uint32_t(k) << (8 * (b % 4));
  }
  return packed;
}

class GlRenderer final : public Renderer {
 public:
  explicit GlRenderer(int llvmpipe_threads) {
    {
      std::lock_guard<std::mutex> lock(g_create_mutex);
      // Checked before OSMesa sees it: Mesa 22.3 crashes on an unknown driver name, and a
      // driver other than llvmpipe would not be the reference this backend stands for.
      if (const char* drv = std::getenv("GALLIUM_DRIVER");
          drv != nullptr && std::string(drv) != "llvmpipe")
        throw Error(std::string("gl backend: GALLIUM_DRIVER=") + drv +
                    " is set; the GL backend renders with llvmpipe only (unset it or set it "
                    "to llvmpipe)");
      if (llvmpipe_threads > 0 && !g_context_created.load() &&
          std::getenv("LP_NUM_THREADS") == nullptr)
        setenv("LP_NUM_THREADS", std::to_string(llvmpipe_threads).c_str(), 0);
      const int attribs[] = {OSMESA_FORMAT,
                             OSMESA_RGBA,
                             OSMESA_DEPTH_BITS,
                             0,
                             OSMESA_STENCIL_BITS,
                             0,
                             OSMESA_ACCUM_BITS,
                             0,
                             OSMESA_PROFILE,
                             OSMESA_CORE_PROFILE,
                             OSMESA_CONTEXT_MAJOR_VERSION,
                             4,
                             OSMESA_CONTEXT_MINOR_VERSION,
                             5,
                             0};
      ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
      if (ctx_ == nullptr)
        throw Error(
            "gl backend: OSMesaCreateContextAttribs could not create an OpenGL 4.5 core "
            "context (is Mesa built with llvmpipe? GALLIUM_DRIVER must be llvmpipe or unset)");
      g_context_created.store(true);
    }
    try {
      make_current();
      api_.load();
      const char* renderer = reinterpret_cast<const char*>(api_.GetString(GL_RENDERER));
      const char* version = reinterpret_cast<const char*>(api_.GetString(GL_VERSION));
      description_ = std::string(version ? version : "?") + " / " + (renderer ? renderer : "?");
      if (renderer == nullptr || std::strstr(renderer, "llvmpipe") == nullptr)
        throw Error("gl backend: OSMesa renders with '" + std::string(renderer ? renderer : "?") +
                    "', not llvmpipe; the GL backend is defined as llvmpipe's output (unset "
                    "GALLIUM_DRIVER)");
      const char* lp = std::getenv("LP_NUM_THREADS");
      description_ += std::string(" / LP_NUM_THREADS=") + (lp ? lp : "unset");
      setup_static_state();
    } catch (...) {
      OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
      OSMesaDestroyContext(ctx_);
      throw;
    }
    release_current();
  }

  ~GlRenderer() override {
    // Deleting the context frees every GL object it owns.
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(ctx_);
  }

  std::string_view name() const override { return kGlRendererName; }
  const std::string& description() const { return description_; }

  FrameBuffers render(const DrawList& list, const RenderOptions& options) override {
    validate(list);
    if (list.shadows != nullptr) {
      validate(list.shadows->volumes);
      if (list.shadows->volumes.width != list.width || list.shadows->volumes.height != list.height)
        throw Error("gl backend: shadow volumes are for another frame size");
    }
    const ChannelMask requested = options.channels;
    const bool want_shadow_channels = (requested & (kChannelShadow | kChannelLabels)) != 0;
    const bool shadow_work = list.shadows != nullptr && !list.shadows->volumes.batches.empty() &&
                             (requested & (kChannelRgb | kChannelShadow | kChannelLabels)) != 0;
    // The shadow channels are made of the shading's by-products (lost, darkened), so they need
    // the shading program even without RGB; with no shadow volumes those are 0 everywhere and
    // the shading is skipped unless RGB is asked for.
    const bool shade = (requested & kChannelRgb) != 0 || (want_shadow_channels && shadow_work);
    ChannelMask ch = requested;
    // Shadow ids and the shadow label's light share need the surface point (metric depth).
    if (requested & (kChannelShadow | kChannelLabels)) ch |= kChannelDepth;
    if (requested & kChannelLabels) ch |= kChannelInstance;
    std::lock_guard<std::mutex> lock(mutex_);
    make_current();
    struct Release {
      GlRenderer* r;
      ~Release() { r->release_current(); }
    } release{this};
    ensure_framebuffer(list.width, list.height);
    upload(list);
    if (shadow_work) upload_volumes(*list.shadows);
    if (shade) {
      upload_textures(list);
      upload_charts(list);
    }
    Image<std::uint16_t> mask_gl;     // stencil shadow mask, GL row order (bottom up)
    Image<std::uint32_t> shading_gl;  // lost | darkened << 16, GL row order
    draw(list, shade, shadow_work ? list.shadows : nullptr, mask_gl, shading_gl);
    FrameBuffers out = read_back(list.width, list.height, ch);
    check_error("render");
    if (want_shadow_channels) {
      const int W = list.width, H = list.height;
      ShadowShading shading{Image<std::uint16_t>(W, H, 1, 0), Image<std::uint8_t>(W, H, 1, 0)};
      if (!shading_gl.empty())
        for (int y = 0; y < H; ++y)
          for (int x = 0; x < W; ++x) {
            const std::uint32_t v = shading_gl.at(x, H - 1 - y);
            shading.lost.at(x, y) = std::uint16_t(v & 0xffffu);
            shading.darkened.at(x, y) = std::uint8_t((v >> 16) & 1u);
          }
      if (requested & kChannelShadow) {
        out.shadow_stencil = Image<std::uint16_t>(W, H, 1, 0);
        if (!mask_gl.empty())
          for (int y = 0; y < H; ++y)
            std::memcpy(&out.shadow_stencil.at(0, H - 1 - y), &mask_gl.at(0, y),
                        sizeof(std::uint16_t) * std::size_t(W));
      }
      finish_shadow_channels(list, options, out.depth, out.instance, shading, out);
    }
    if (!(requested & kChannelDepth)) {
      out.depth = {};
      out.window_depth = {};
    }
    if (!(requested & kChannelInstance)) out.instance = {};
    return out;
  }

 private:
  void make_current() {
    // The 1x1 window buffer is never drawn into (everything goes to the FBO); OSMesa needs one
    // to make the context current.
    if (!OSMesaMakeCurrent(ctx_, window_buffer_, GL_UNSIGNED_BYTE, 1, 1))
      throw Error("gl backend: OSMesaMakeCurrent failed");
  }
  void release_current() {
    // Leave no context current on this thread so another renderer (or thread) can use its own.
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  }

  void check_error(const char* where) {
    const GLenum e = api_.GetError();
    if (e != GL_NO_ERROR) throw Error("gl backend: GL error 0x" + hex(e) + " during " + where);
  }
  static std::string hex(unsigned v) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%04x", v);
    return buf;
  }

  GLuint compile(GLenum type, const char* src) {
    const GLuint s = api_.CreateShader(type);
    api_.ShaderSource(s, 1, &src, nullptr);
    api_.CompileShader(s);
    GLint ok = 0;
    api_.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[4096] = {};
      api_.GetShaderInfoLog(s, sizeof log, nullptr, log);
      throw Error(std::string("gl backend: shader does not compile: ") + log);
    }
    return s;
  }

  // One linked program and its uniform locations.
  struct Program {
    GLuint id = 0;
    GLint light_count = -1, ambient = -1, albedo = -1, has_texture = -1, ids = -1, shadowed = -1;
    GLint chart = -1, chart_size = -1, light_factor = -1, indirect = -1, light_mask = -1;
  };

  Program link(bool shade) {
    const std::string fs_src =
        std::string("#version 450 core\n#define SYNMOV_SHADE ") + (shade ? "1" : "0") +
        "\n#define SYNMOV_MAX_LIGHTS " + std::to_string(gl::kMaxLights) +
        "\n#define SYNMOV_MAX_SHADOW_LIGHTS " + std::to_string(kMaxShadowLights) + "u" +
        "\n#define SYNMOV_MAX_BAKED_LIGHTS " + std::to_string(kMaxBakedLights) +
        "\n#define SYNMOV_MAX_BAKED_LIGHTS_U " + std::to_string(kMaxBakedLights) + "u" +
        // By bit pattern, so that no decimal-to-float conversion in the GLSL compiler is involved.
        "\n#define SYNMOV_SHADOW_KEEP uintBitsToFloat(" +
        std::to_string(std::bit_cast<std::uint32_t>(kShadowKeepShare)) + "u)" +
        "\n#define SYNMOV_SRGB_BUCKETS " + std::to_string(gl::kSrgbBuckets) +
        "\n#define SYNMOV_SRGB_ZERO_BELOW (1.0 / 8192.0)\n" + gl::kFragmentShader;
    const GLuint vs = compile(GL_VERTEX_SHADER, gl::kVertexShader);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, fs_src.c_str());
    Program p;
    p.id = api_.CreateProgram();
    api_.AttachShader(p.id, vs);
    api_.AttachShader(p.id, fs);
    api_.LinkProgram(p.id);
    api_.DeleteShader(vs);
    api_.DeleteShader(fs);
    GLint ok = 0;
    api_.GetProgramiv(p.id, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[4096] = {};
      api_.GetProgramInfoLog(p.id, sizeof log, nullptr, log);
      throw Error(std::string("gl backend: shader program does not link: ") + log);
    }
    api_.UseProgram(p.id);
    p.light_count = api_.GetUniformLocation(p.id, "u_light_count");
    p.ambient = api_.GetUniformLocation(p.id, "u_ambient");
    p.albedo = api_.GetUniformLocation(p.id, "u_albedo");
    p.has_texture = api_.GetUniformLocation(p.id, "u_has_texture");
    p.ids = api_.GetUniformLocation(p.id, "u_ids");
    if (shade) {
      api_.Uniform1i(api_.GetUniformLocation(p.id, "u_texture"), gl::kTextureUnit);
      api_.Uniform1i(api_.GetUniformLocation(p.id, "u_shadow_mask"), gl::kShadowMaskUnit);
      api_.Uniform1i(api_.GetUniformLocation(p.id, "u_chart_visible"), gl::kChartVisibleUnit);
      api_.Uniform1i(api_.GetUniformLocation(p.id, "u_chart_indirect"), gl::kChartIndirectUnit);
      p.shadowed = api_.GetUniformLocation(p.id, "u_shadowed");
      api_.Uniform1i(p.shadowed, 0);
      p.chart = api_.GetUniformLocation(p.id, "u_chart");
      p.chart_size = api_.GetUniformLocation(p.id, "u_chart_size");
      p.light_factor = api_.GetUniformLocation(p.id, "u_light_factor");
      p.indirect = api_.GetUniformLocation(p.id, "u_indirect");
      p.light_mask = api_.GetUniformLocation(p.id, "u_light_mask");
    }
    return p;
  }

  // A program of the pass-through vertex shader and a complete fragment shader source.
  GLuint link_simple(const char* fs_src) {
    const GLuint vs = compile(GL_VERTEX_SHADER, gl::kVertexShader);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, fs_src);
    const GLuint id = api_.CreateProgram();
    api_.AttachShader(id, vs);
    api_.AttachShader(id, fs);
    api_.LinkProgram(id);
    api_.DeleteShader(vs);
    api_.DeleteShader(fs);
    GLint ok = 0;
    api_.GetProgramiv(id, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[4096] = {};
      api_.GetProgramInfoLog(id, sizeof log, nullptr, log);
      throw Error(std::string("gl backend: shadow program does not link: ") + log);
    }
    return id;
  }

  void setup_static_state() {
    shade_ = link(true);
    ids_only_ = link(false);
    volume_program_ = link_simple(gl::kVolumeFragmentShader);
    mask_program_ = link_simple(gl::kMaskFragmentShader);
    mask_bit_ = api_.GetUniformLocation(mask_program_, "u_bit");
    api_.GenTextures(1, &mask_texture_);
    api_.GenBuffers(2, chart_buffers_);
    api_.GenTextures(2, chart_textures_);

    // Vertex array of the shadow volumes (and the full-screen pair appended to them).
    api_.GenVertexArrays(1, &volume_vao_);
    api_.BindVertexArray(volume_vao_);
    api_.GenBuffers(1, &volume_vbo_);
    api_.GenBuffers(1, &volume_ibo_);
    api_.BindBuffer(GL_ARRAY_BUFFER, volume_vbo_);
    api_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, volume_ibo_);
    api_.EnableVertexAttribArray(gl::kAttribClip);
    api_.VertexAttribPointer(gl::kAttribClip, 4, GL_FLOAT, GL_FALSE, sizeof(DrawVertex),
                             reinterpret_cast<const void*>(offsetof(DrawVertex, clip)));

    api_.GenVertexArrays(1, &vao_);
    api_.BindVertexArray(vao_);
    api_.GenBuffers(1, &vbo_);
    api_.GenBuffers(1, &ibo_);
    api_.GenBuffers(1, &tables_);
    api_.GenBuffers(1, &lights_);
    api_.BindBuffer(GL_ARRAY_BUFFER, vbo_);
    api_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);  // VAO state
    const auto attrib = [&](GLuint loc, GLint n, std::size_t offset) {
      api_.EnableVertexAttribArray(loc);
      api_.VertexAttribPointer(loc, n, GL_FLOAT, GL_FALSE, sizeof(DrawVertex),
                               reinterpret_cast<const void*>(offset));
    };
    attrib(gl::kAttribClip, 4, offsetof(DrawVertex, clip));
    attrib(gl::kAttribWorld, 3, offsetof(DrawVertex, world));
    attrib(gl::kAttribNormal, 3, offsetof(DrawVertex, normal));
    attrib(gl::kAttribUv, 2, offsetof(DrawVertex, uv));
    attrib(gl::kAttribLightmap, 2, offsetof(DrawVertex, lightmap));

    const std::vector<float> thresholds(srgb8_thresholds().begin(), srgb8_thresholds().end());
    std::vector<float> tables = thresholds;
    for (int i = 0; i < 256; ++i) tables.push_back(srgb8_to_linear(std::uint8_t(i)));
    const std::vector<std::uint32_t> buckets = srgb8_buckets(thresholds);
    const std::size_t float_bytes = tables.size() * sizeof(float);
    tables.resize(tables.size() + buckets.size());
    std::memcpy(tables.data() + 512, buckets.data(), buckets.size() * sizeof(std::uint32_t));
    SYNMOV_INVARIANT(float_bytes == 512 * sizeof(float), "srgb_tables_layout");
    api_.BindBuffer(GL_UNIFORM_BUFFER, tables_);
    api_.BufferData(GL_UNIFORM_BUFFER, GLsizeiptr(tables.size() * sizeof(float)), tables.data(),
                    GL_STATIC_DRAW);
    api_.BindBufferBase(GL_UNIFORM_BUFFER, gl::kBindingTables, tables_);

    // Fixed-function state (docs/gl-backend.md): clip space z in [0, w] maps to window depth
    // z/w with no remapping; window y up (row 0 = bottom, flipped at read-back).
    api_.ClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    api_.DepthRange(0.0, 1.0);
    api_.Enable(GL_DEPTH_TEST);
    api_.DepthFunc(GL_LESS);
    api_.DepthMask(GL_TRUE);
    api_.Disable(GL_DEPTH_CLAMP);
    api_.Disable(GL_CULL_FACE);
    api_.Disable(GL_BLEND);
    api_.Disable(GL_DITHER);
    api_.Disable(GL_MULTISAMPLE);
    api_.Disable(GL_STENCIL_TEST);
    api_.Disable(GL_SCISSOR_TEST);
    api_.Disable(GL_POLYGON_OFFSET_FILL);
    api_.Disable(GL_FRAMEBUFFER_SRGB);
    api_.Disable(GL_RASTERIZER_DISCARD);
    api_.PixelStorei(GL_PACK_ALIGNMENT, 1);
    api_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    api_.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size_);
    GLint dims[2] = {0, 0};
    api_.GetIntegerv(GL_MAX_VIEWPORT_DIMS, dims);
    max_size_ = std::min({max_size_, dims[0], dims[1]});
    api_.GetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texture_buffer_);
    check_error("context setup");
  }

  void validate(const DrawList& list) const {
    if (list.lights.size() > std::size_t(gl::kMaxLights))
      throw Error("gl backend: " + std::to_string(list.lights.size()) + " lights, at most " +
                  std::to_string(gl::kMaxLights) + " supported");
    if (list.width <= 0 || list.height <= 0 || list.width > max_size_ || list.height > max_size_)
      throw Error("gl backend: draw list size " + std::to_string(list.width) + "x" +
                  std::to_string(list.height) + " outside 1.." + std::to_string(max_size_) +
                  " (this OpenGL's renderbuffer limit)");
    validate_draw_list(list);  // the input rules both backends share
  }

  void ensure_framebuffer(int w, int h) {
    if (fbo_ != 0 && w == fb_width_ && h == fb_height_) return;
    if (fbo_ != 0) {
      api_.DeleteFramebuffers(1, &fbo_);
      api_.DeleteRenderbuffers(kRenderbuffers, rbo_);
    }
    api_.GenFramebuffers(1, &fbo_);
    api_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    api_.GenRenderbuffers(kRenderbuffers, rbo_);
    // Attachment 3: the shadow light mask (bit l: light l blocked), written by logic op OR.
    // Attachment 4: the shading's shadow by-products, lost | darkened << 16 (docs/shading.md).
    const GLenum formats[kRenderbuffers] = {GL_RGBA8, GL_R32F, GL_RG16UI, GL_DEPTH24_STENCIL8,
                                            GL_R16UI, GL_R32UI};
    const GLenum points[kRenderbuffers] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1,
                                           GL_COLOR_ATTACHMENT2, GL_DEPTH_STENCIL_ATTACHMENT,
                                           GL_COLOR_ATTACHMENT3, GL_COLOR_ATTACHMENT4};
    for (int i = 0; i < kRenderbuffers; ++i) {
      api_.BindRenderbuffer(GL_RENDERBUFFER, rbo_[i]);
      api_.RenderbufferStorage(GL_RENDERBUFFER, formats[i], w, h);
      api_.FramebufferRenderbuffer(GL_FRAMEBUFFER, points[i], GL_RENDERBUFFER, rbo_[i]);
    }
    const GLenum draw_buffers[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1,
                                    GL_COLOR_ATTACHMENT2};
    api_.DrawBuffers(3, draw_buffers);
    const GLenum status = api_.CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      throw Error("gl backend: framebuffer incomplete (status 0x" + hex(status) + ")");
    api_.Viewport(0, 0, w, h);
    fb_width_ = w;
    fb_height_ = h;
    check_error("framebuffer setup");
  }

  void upload(const DrawList& list) {
    api_.BindBuffer(GL_ARRAY_BUFFER, vbo_);
    api_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(list.vertices.size() * sizeof(DrawVertex)),
                    list.vertices.data(), GL_STREAM_DRAW);
    api_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);
    api_.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                    GLsizeiptr(list.indices.size() * sizeof(std::uint32_t)), list.indices.data(),
                    GL_STREAM_DRAW);
    // The whole block is always uploaded (a binding smaller than the block is undefined).
    std::vector<float> lights(std::size_t(gl::kMaxLights) * 12, 0.0f);
    std::size_t at = 0;
    for (const ShadingLight& l : list.lights) {
      // .w of the position: the range window's 1 / radius^2 (0 = no window).
      const float w[3] = {l.inv_radius2, 0.0f, 0.0f};
      int k = 0;
      for (const glm::vec3& v : {l.position, l.intensity, l.attenuation}) {
        lights[at++] = v.x;
        lights[at++] = v.y;
        lights[at++] = v.z;
        lights[at++] = w[k++];
      }
    }
    api_.BindBuffer(GL_UNIFORM_BUFFER, lights_);
    api_.BufferData(GL_UNIFORM_BUFFER, GLsizeiptr(lights.size() * sizeof(float)), lights.data(),
                    GL_STREAM_DRAW);
    api_.BindBufferBase(GL_UNIFORM_BUFFER, gl::kBindingLights, lights_);
    api_.UseProgram(shade_.id);
    api_.Uniform1ui(shade_.light_count, GLuint(list.lights.size()));
    api_.Uniform3f(shade_.ambient, list.ambient.x, list.ambient.y, list.ambient.z);
    check_error("upload");
  }

  // The volume triangles of every light, then a full-screen pair of triangles at window depth
  // 1 (clip z = w = 1) used to turn stencil results into mask bits.
  void upload_volumes(const ShadowVolumes& sv) {
    std::vector<DrawVertex> verts = sv.volumes.vertices;
    std::vector<std::uint32_t> idx = sv.volumes.indices;
    const std::uint32_t base = std::uint32_t(verts.size());
    DrawVertex v{};
    for (const glm::vec2 c :
         {glm::vec2(-1, -1), glm::vec2(1, -1), glm::vec2(1, 1), glm::vec2(-1, 1)}) {
      v.clip = glm::vec4(c.x, c.y, 1.0f, 1.0f);
      verts.push_back(v);
    }
    quad_first_ = std::uint32_t(idx.size());
    for (std::uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) idx.push_back(base + k);
    api_.BindVertexArray(volume_vao_);
    api_.BindBuffer(GL_ARRAY_BUFFER, volume_vbo_);
    api_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(verts.size() * sizeof(DrawVertex)), verts.data(),
                    GL_STREAM_DRAW);
    api_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, volume_ibo_);
    api_.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(idx.size() * sizeof(std::uint32_t)),
                    idx.data(), GL_STREAM_DRAW);
    api_.BindVertexArray(vao_);
    check_error("shadow volume upload");
  }

  void draw_quad() {
    api_.DrawElements(GL_TRIANGLES, 6, GL_UNSIGNED_INT,
                      reinterpret_cast<const void*>(std::size_t(quad_first_) * 4));
  }

  // Per light: depth-fail stencil counting of its volumes against the final depths, then its
  // bit ORed into attachment 3 where the stencil is non-zero on covered pixels (the quad at
  // depth 1 passes GL_GREATER exactly where some geometry was drawn: stored depth < 0xffffff).
  // Reads the mask back (GL rows) and leaves the stencil cleared, depth untouched.
  void shadow_passes(const ShadowVolumes& sv, Image<std::uint16_t>& mask_gl) {
    const GLenum only_mask[4] = {GL_NONE, GL_NONE, GL_NONE, GL_COLOR_ATTACHMENT3};
    const GLenum three[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    const GLint zero_i = 0;
    const GLuint zero_u[4] = {0, 0, 0, 0};
    api_.BindVertexArray(volume_vao_);
    api_.DrawBuffers(4, only_mask);
    api_.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    api_.ClearBufferuiv(GL_COLOR, 3, zero_u);
    api_.DepthMask(GL_FALSE);
    api_.Enable(GL_STENCIL_TEST);
    api_.StencilMask(0xff);
    for (std::size_t b = 0; b < sv.volumes.batches.size(); ++b) {
      const DrawBatch& batch = sv.volumes.batches[b];
      api_.ClearBufferiv(GL_STENCIL, 0, &zero_i);
      api_.UseProgram(volume_program_);
      api_.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
      api_.DepthFunc(GL_LESS);
      api_.StencilFunc(GL_ALWAYS, 0, 0xff);
      api_.StencilOpSeparate(GL_BACK, GL_KEEP, GL_INCR_WRAP, GL_KEEP);
      api_.StencilOpSeparate(GL_FRONT, GL_KEEP, GL_DECR_WRAP, GL_KEEP);
      api_.DrawElements(GL_TRIANGLES, GLsizei(batch.index_count), GL_UNSIGNED_INT,
                        reinterpret_cast<const void*>(std::size_t(batch.first_index) * 4));
      api_.UseProgram(mask_program_);
      api_.Uniform1ui(mask_bit_, GLuint(1u << sv.light_of_batch[b]));
      api_.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
      api_.Enable(GL_COLOR_LOGIC_OP);
      api_.LogicOp(GL_OR);
      api_.DepthFunc(GL_GREATER);
      api_.StencilFunc(GL_NOTEQUAL, 0, 0xff);
      api_.StencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
      draw_quad();
      api_.Disable(GL_COLOR_LOGIC_OP);
    }
    api_.ReadBuffer(GL_COLOR_ATTACHMENT3);
    mask_gl = Image<std::uint16_t>(fb_width_, fb_height_, 1, 0);
    api_.ReadPixels(0, 0, fb_width_, fb_height_, GL_RED_INTEGER, GL_UNSIGNED_SHORT,
                    mask_gl.pixels.data());
    api_.ClearBufferiv(GL_STENCIL, 0, &zero_i);
    api_.DrawBuffers(3, three);
    api_.DepthFunc(GL_LESS);
    api_.DepthMask(GL_TRUE);
    api_.Disable(GL_STENCIL_TEST);
    api_.BindVertexArray(vao_);
    check_error("shadow passes");
  }

  // Uploads each texture the batches use once per render, into its own texture object.
  // Raw sRGB bytes as an unsigned-integer texture: the shader fetches the texel it chose itself
  // and decodes it through the same table as the software path (no GL filtering or sRGB
  // decode is involved). Row 0 of the image (v = 0) is texel row 0 of the GL texture.
  void upload_textures(const DrawList& list) {
    const std::size_t n = list.textures ? list.textures->size() : 0;
    if (texture_names_.size() < n) {
      const std::size_t old = texture_names_.size();
      texture_names_.resize(n, 0);
      api_.GenTextures(GLsizei(n - old), texture_names_.data() + old);
    }
    std::vector<bool> used(n, false);
    for (const DrawBatch& b : list.batches)
      if (const int t = list.materials[b.material].texture; t >= 0) used[t] = true;
    api_.ActiveTexture(GL_TEXTURE0 + gl::kTextureUnit);
    for (std::size_t t = 0; t < n; ++t) {
      if (!used[t]) continue;
      const Image<std::uint8_t>& img = (*list.textures)[t];
      api_.BindTexture(GL_TEXTURE_2D, texture_names_[t]);
      api_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      api_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      api_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
      api_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGB8UI, img.width, img.height, 0, GL_RGB_INTEGER,
                      GL_UNSIGNED_BYTE, img.pixels.data());
    }
    check_error("texture upload");
  }

  // The lightmap charts the batches use, concatenated into two texture buffers (visibility
  // R16UI, indirect RGB32F) read with texelFetch only: no sampler filtering, the shader does the
  // bilinear weights itself (docs/shading.md). Buffers rather than a 2D atlas: no packing, and
  // no limit of 16384 texels per row. Also records each chart's first texel and the lights
  // that reach it (OR of its visibility bits, computed here rather than trusting any_visible,
  // since skipping a light must be exact).
  void upload_charts(const DrawList& list) {
    const std::size_t n = list.charts ? list.charts->size() : 0;
    chart_first_.assign(n, -1);
    chart_lights_.assign(n, 0);
    std::vector<std::uint16_t> visible;
    std::vector<glm::vec3> indirect;
    for (const DrawBatch& b : list.batches) {
      if (b.chart < 0 || b.index_count == 0 || chart_first_[b.chart] >= 0) continue;
      const LightmapChart& c = (*list.charts)[b.chart];
      const std::size_t at = visible.size();
      if (at + c.visible.size() > std::size_t(max_texture_buffer_))
        throw Error("gl backend: the lightmap charts of this draw list hold more than " +
                    std::to_string(max_texture_buffer_) +
                    " texels (GL_MAX_TEXTURE_BUFFER_SIZE of this OpenGL)");
      chart_first_[b.chart] = int(at);
      std::uint16_t any = 0;
      for (std::uint16_t v : c.visible) any |= v;
      chart_lights_[b.chart] = any;
      visible.insert(visible.end(), c.visible.begin(), c.visible.end());
      indirect.insert(indirect.end(), c.indirect.begin(), c.indirect.end());
    }
    if (visible.empty()) {  // keep the buffers non-empty: the textures stay complete
      visible.push_back(0);
      indirect.push_back(glm::vec3(0.0f));
    }
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "RGB32F texels are tight vec3s");
    const GLenum formats[2] = {GL_R16UI, GL_RGB32F};
    const int units[2] = {gl::kChartVisibleUnit, gl::kChartIndirectUnit};
    const void* data[2] = {visible.data(), indirect.data()};
    const std::size_t bytes[2] = {visible.size() * sizeof(std::uint16_t),
                                  indirect.size() * sizeof(glm::vec3)};
    for (int i = 0; i < 2; ++i) {
      api_.BindBuffer(GL_TEXTURE_BUFFER, chart_buffers_[i]);
      api_.BufferData(GL_TEXTURE_BUFFER, GLsizeiptr(bytes[i]), data[i], GL_STREAM_DRAW);
      api_.ActiveTexture(GL_TEXTURE0 + units[i]);
      api_.BindTexture(GL_TEXTURE_BUFFER, chart_textures_[i]);
      api_.TexBuffer(GL_TEXTURE_BUFFER, formats[i], chart_buffers_[i]);
    }
    api_.BindBuffer(GL_TEXTURE_BUFFER, 0);
    api_.ActiveTexture(GL_TEXTURE0 + gl::kTextureUnit);
    check_error("lightmap chart upload");
  }

  // Per-batch uniforms of the baked light: chart position and size, or factors and indirect
  // light, and the lights (< 16) that can reach the batch at all. Set only when they change
  // (most batches share the defaults): llvmpipe re-uploads the constants after every change.
  struct BakedUniforms {
    int chart = -2;  // never a batch's value: the first batch sets everything
    int first = 0, width = 0, height = 0;
    std::array<float, kMaxBakedLights> factor{};
    glm::vec3 indirect{0.0f};
    std::uint32_t reach = 0;
    bool factors_set = false;  // factor and indirect hold what the program has
  };
  void set_baked_light(const Program& prog, const DrawBatch& b, BakedUniforms& cur) {
    const bool first = cur.chart == -2;
    if (b.chart >= 0) {
      const LightmapChart& c = (*list_charts_)[b.chart];
      if (first || cur.chart != b.chart) {
        if (first || cur.first != chart_first_[b.chart] || cur.chart < 0)
          api_.Uniform1i(prog.chart, chart_first_[b.chart]);
        if (first || cur.width != c.width || cur.height != c.height)
          api_.Uniform2i(prog.chart_size, c.width, c.height);
        if (first || cur.reach != chart_lights_[b.chart])
          api_.Uniform1ui(prog.light_mask, chart_lights_[b.chart]);
        cur.chart = b.chart;
        cur.first = chart_first_[b.chart];
        cur.width = c.width;
        cur.height = c.height;
        cur.reach = chart_lights_[b.chart];
      }
      return;
    }
    std::uint32_t reach = 0;
    for (int l = 0; l < kMaxBakedLights; ++l)
      if (b.light_factor[l] != 0.0f) reach |= 1u << l;
    if (first || cur.chart != -1) api_.Uniform1i(prog.chart, -1);
    if (!cur.factors_set || cur.factor != b.light_factor)
      api_.Uniform1fv(prog.light_factor, kMaxBakedLights, b.light_factor.data());
    if (!cur.factors_set || cur.indirect != b.indirect)
      api_.Uniform3f(prog.indirect, b.indirect.x, b.indirect.y, b.indirect.z);
    if (first || cur.reach != reach) api_.Uniform1ui(prog.light_mask, reach);
    cur.chart = -1;
    cur.factor = b.light_factor;
    cur.indirect = b.indirect;
    cur.factors_set = true;
    cur.reach = reach;
  }

  // One pass over the batches in list order with `prog`.
  void draw_batches(const DrawList& list, const Program& prog, bool shade) {
    api_.UseProgram(prog.id);
    BakedUniforms baked;
    for (const DrawBatch& b : list.batches) {
      if (b.index_count == 0) continue;
      if (shade) {
        const Material& m = list.materials[b.material];
        api_.Uniform3f(prog.albedo, m.albedo.x, m.albedo.y, m.albedo.z);
        api_.Uniform1i(prog.has_texture, m.texture >= 0 ? 1 : 0);
        if (m.texture >= 0) api_.BindTexture(GL_TEXTURE_2D, texture_names_[m.texture]);
        set_baked_light(prog, b, baked);
      }
      api_.Uniform2ui(prog.ids, b.instance_id, b.object_id);
      api_.DrawElements(GL_TRIANGLES, GLsizei(b.index_count), GL_UNSIGNED_INT,
                        reinterpret_cast<const void*>(std::size_t(b.first_index) * 4));
    }
  }

  void draw(const DrawList& list, bool shade, const ShadowVolumes* shadows,
            Image<std::uint16_t>& mask_gl, Image<std::uint32_t>& shading_gl) {
    list_charts_ = list.charts;
    api_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    api_.BindVertexArray(vao_);
    // Clear values: colour black, metric depth +inf (empty), ids 0, window depth 1.0
    // (0xffffff), stencil 0.
    const GLfloat black[4] = {0, 0, 0, 1};
    const GLfloat inf[4] = {std::numeric_limits<float>::infinity(), 0, 0, 0};
    const GLuint zero[4] = {0, 0, 0, 0};
    api_.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    api_.DepthMask(GL_TRUE);
    api_.StencilMask(0xff);
    api_.ClearBufferfv(GL_COLOR, 0, black);
    api_.ClearBufferfv(GL_COLOR, 1, inf);
    api_.ClearBufferuiv(GL_COLOR, 2, zero);
    api_.ClearBufferfi(GL_DEPTH_STENCIL, 0, 1.0f, 0);
    // Batches in list order: GL executes draws in submission order, so with GL_LESS the first
    // of equal depths wins, as in the software renderer.
    if (!shade) {
      api_.Disable(GL_STENCIL_TEST);
      api_.DepthFunc(GL_LESS);
      draw_batches(list, ids_only_, false);
      if (shadows != nullptr) shadow_passes(*shadows, mask_gl);
      check_error("draw");
      return;
    }
    // With shading: a depth pre-pass, then shading only of the fragment that won, so each
    // pixel is shaded once however deep the overdraw. Pass 1 (no colour writes) resolves depth
    // with GL_LESS exactly as a single pass would and marks covered pixels with stencil 1.
    // Pass 2 re-draws in the same order with GL_EQUAL and no depth writes; the stencil test
    // (== 1, then incremented to 2) lets only the first fragment at the final depth through:
    // the winner of pass 1 (the first in order with the least depth), and never a fragment on
    // an uncovered pixel whose depth happens to equal the clear value 0xffffff. Both passes
    // rasterize the same triangles with the same state, so their fragment depths are equal.
    api_.Enable(GL_STENCIL_TEST);
    api_.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    api_.DepthFunc(GL_LESS);
    api_.StencilFunc(GL_ALWAYS, 1, 0xff);
    api_.StencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    draw_batches(list, ids_only_, false);
    if (shadows != nullptr) {
      // The shadow passes between the depth pre-pass and shading; they use the stencil, so the
      // "covered" marks are restored afterwards from the depth buffer (covered exactly where
      // the stored depth is below the clear value, which the depth-1 quad tests).
      shadow_passes(*shadows, mask_gl);
      api_.ActiveTexture(GL_TEXTURE0 + gl::kShadowMaskUnit);
      api_.BindTexture(GL_TEXTURE_2D, mask_texture_);
      api_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      api_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      api_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
      api_.TexImage2D(GL_TEXTURE_2D, 0, GL_R16UI, fb_width_, fb_height_, 0, GL_RED_INTEGER,
                      GL_UNSIGNED_SHORT, mask_gl.pixels.data());
      api_.ActiveTexture(GL_TEXTURE0 + gl::kTextureUnit);
      api_.BindVertexArray(volume_vao_);
      api_.Enable(GL_STENCIL_TEST);
      api_.UseProgram(mask_program_);
      api_.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
      api_.DepthMask(GL_FALSE);
      api_.DepthFunc(GL_GREATER);
      api_.StencilFunc(GL_ALWAYS, 1, 0xff);
      api_.StencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
      draw_quad();
      api_.BindVertexArray(vao_);
      api_.UseProgram(shade_.id);
      api_.Uniform1i(shade_.shadowed, 1);
    }
    api_.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    if (shadows != nullptr) {
      // The shading also writes its shadow by-products (lost, darkened) into attachment 4.
      const GLenum with_shading[5] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1,
                                      GL_COLOR_ATTACHMENT2, GL_NONE, GL_COLOR_ATTACHMENT4};
      const GLuint zero_u[4] = {0, 0, 0, 0};
      api_.DrawBuffers(5, with_shading);
      api_.ClearBufferuiv(GL_COLOR, 4, zero_u);
    }
    api_.DepthMask(GL_FALSE);
    api_.DepthFunc(GL_EQUAL);
    api_.StencilFunc(GL_EQUAL, 1, 0xff);
    api_.StencilOp(GL_KEEP, GL_KEEP, GL_INCR);
    draw_batches(list, shade_, true);
    if (shadows != nullptr) {
      api_.Uniform1i(shade_.shadowed, 0);
      api_.ReadBuffer(GL_COLOR_ATTACHMENT4);
      shading_gl = Image<std::uint32_t>(fb_width_, fb_height_, 1, 0);
      api_.ReadPixels(0, 0, fb_width_, fb_height_, GL_RED_INTEGER, GL_UNSIGNED_INT,
                      shading_gl.pixels.data());
      const GLenum three[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
      api_.DrawBuffers(3, three);
    }
    api_.DepthMask(GL_TRUE);
    api_.DepthFunc(GL_LESS);
    api_.Disable(GL_STENCIL_TEST);
    check_error("draw");
  }

  // Reads rows bottom-up (GL) into an image whose row 0 is the top.
  template <class T>
  void read_flipped(GLenum format, GLenum type, int w, int h, int channels, Image<T>& out) {
    std::vector<T> rows(std::size_t(w) * h * channels);
    api_.ReadPixels(0, 0, w, h, format, type, rows.data());
    out = Image<T>(w, h, channels);
    const std::size_t row = std::size_t(w) * channels;
    for (int y = 0; y < h; ++y)
      std::memcpy(&out.pixels[std::size_t(h - 1 - y) * row], &rows[std::size_t(y) * row],
                  row * sizeof(T));
  }

  FrameBuffers read_back(int w, int h, ChannelMask channels) {
    FrameBuffers fb;
    if (channels & kChannelRgb) {
      api_.ReadBuffer(GL_COLOR_ATTACHMENT0);
      read_flipped(GL_RGB, GL_UNSIGNED_BYTE, w, h, 3, fb.rgb);
    }
    if (channels & kChannelDepth) {
      api_.ReadBuffer(GL_COLOR_ATTACHMENT1);
      read_flipped(GL_RED, GL_FLOAT, w, h, 1, fb.depth);
      // DEPTH24_STENCIL8 read as packed 24_8: the stored 24 depth bits, untouched by any float
      // conversion (tests/gl_backend pins this against known depths).
      read_flipped(GL_DEPTH_STENCIL, GL_UNSIGNED_INT_24_8, w, h, 1, fb.window_depth);
      for (std::uint32_t& d : fb.window_depth.pixels) d >>= 8;
    }
    if (channels & (kChannelInstance | kChannelObject)) {
      Image<std::uint16_t> ids;
      api_.ReadBuffer(GL_COLOR_ATTACHMENT2);
      read_flipped(GL_RG_INTEGER, GL_UNSIGNED_SHORT, w, h, 2, ids);
      if (channels & kChannelInstance) fb.instance = Image<std::uint16_t>(w, h, 1);
      if (channels & kChannelObject) fb.object = Image<std::uint16_t>(w, h, 1);
      for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
        if (channels & kChannelInstance) fb.instance.pixels[i] = ids.pixels[2 * i];
        if (channels & kChannelObject) fb.object.pixels[i] = ids.pixels[2 * i + 1];
      }
    }
    return fb;
  }

  OSMesaContext ctx_ = nullptr;
  std::uint8_t window_buffer_[4] = {};
  gl::Api api_;
  std::mutex mutex_;
  std::string description_;
  GLint max_size_ = 0;
  Program shade_, ids_only_;
  GLuint vao_ = 0, vbo_ = 0, ibo_ = 0, tables_ = 0, lights_ = 0;
  std::vector<GLuint> texture_names_;  // one texture object per DrawList texture index
  static constexpr int kRenderbuffers = 6;
  GLuint fbo_ = 0, rbo_[kRenderbuffers] = {};
  GLint max_texture_buffer_ = 0;
  GLuint chart_buffers_[2] = {}, chart_textures_[2] = {};  // visibility, indirect
  std::vector<int> chart_first_;             // per chart: first texel in the buffers, -1 unused
  std::vector<std::uint16_t> chart_lights_;  // per chart: OR of its visibility bits
  const std::vector<LightmapChart>* list_charts_ = nullptr;  // charts of the list being drawn
  GLuint volume_program_ = 0, mask_program_ = 0, mask_texture_ = 0;
  GLint mask_bit_ = -1;
  GLuint volume_vao_ = 0, volume_vbo_ = 0, volume_ibo_ = 0;
  std::uint32_t quad_first_ = 0;  // first index of the full-screen pair in the volume buffer
  int fb_width_ = 0, fb_height_ = 0;
};

}  // namespace

std::unique_ptr<Renderer> make_gl_renderer() {
  return make_gl_renderer(0);
}

std::unique_ptr<Renderer> make_gl_renderer(int llvmpipe_threads) {
  if (llvmpipe_threads < 0)
    throw Error("gl backend: llvmpipe thread count " + std::to_string(llvmpipe_threads) +
                " is negative");
  return std::make_unique<GlRenderer>(llvmpipe_threads);
}

std::string gl_renderer_description(const Renderer& gl_renderer) {
  const auto* r = dynamic_cast<const GlRenderer*>(&gl_renderer);
  if (r == nullptr)
    throw Error("gl_renderer_description: renderer '" + std::string(gl_renderer.name()) +
                "' is not the GL backend");
  return r->description();
}

}  // namespace synmov
