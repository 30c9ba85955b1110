// synmov core: scene model, camera maths, images, the draw list shared by both render
// backends, deterministic random streams, and the renderer interface.
//
// Frames and units (see docs/frames.md):
//  - World: right-handed, z up, metres, floor at z = 0.
//  - Camera: OpenCV pinhole. Camera frame x right, y down, z forward (optical axis).
//    X_cam = R * X_world + t. Pixel (u, v) = (fx * x / z + cx, fy * y / z + cy); the centre of
//    the top-left pixel is (0, 0). Images are stored row 0 = top.
//  - Clip space (what the backends rasterize): OpenGL clip coordinates with the depth range
//    [0, 1] (glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE)) and the far plane at infinity:
//      x_c = (2 fx / W) x + (2 (cx + 0.5) / W - 1) z
//      y_c = -(2 fy / H) y + (1 - 2 (cy + 0.5) / H) z
//      z_c = z - near,  w_c = z
//    so window x = u + 0.5, window y (GL, y up) = H - (v + 0.5), window depth = 1 - near / z.
//  - Colours: linear RGB in [0, inf) for albedo and light intensities; images are 8-bit sRGB.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace synmov {

// ---------------------------------------------------------------------------------------------
// Errors

/// Base of every error synmov throws at its public API. what() is a complete sentence.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad scene or model input. what() = "<file>: <json path>: <reason>".
class SceneError : public Error {
 public:
  SceneError(std::string file, std::string json_path, std::string reason);
  const std::string& file() const { return file_; }
  /// JSON pointer style path, e.g. "/cameras/2/fx"; empty for whole-file errors.
  const std::string& json_path() const { return json_path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_, json_path_, reason_;
};

/// A broken internal invariant (a bug in synmov, not bad input).
class InvariantError : public Error {
 public:
  using Error::Error;
};

[[noreturn]] void invariant_failed(const char* name, const char* expr, const char* file, int line);

/// Named invariant check, active in every build type: SYNMOV_INVARIANT(n > 0, "mesh_has_faces").
#define SYNMOV_INVARIANT(cond, name) \
  ((cond) ? (void)0 : ::synmov::invariant_failed(name, #cond, __FILE__, __LINE__))

// ---------------------------------------------------------------------------------------------
// Deterministic random streams

/// Counter-based random stream keyed by (scene seed, entity, frame/purpose): the same key gives
/// the same numbers on every machine, whatever else has been drawn before. Never seeded by the
/// clock or a global counter.
class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t entity, std::uint64_t stream = 0);
  std::uint64_t next_u64();
  /// Uniform in [0, 1), 53 random bits.
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi);
  /// Standard normal (Box-Muller, no cached second value).
  double normal();

 private:
  std::uint64_t key_, counter_ = 0;
};

/// SplitMix64 finaliser: a stateless 64-bit mix used to derive keys.
std::uint64_t mix64(std::uint64_t x);

// ---------------------------------------------------------------------------------------------
// Images

/// Interleaved image, row 0 = top, pixel (x, y) channel c at pixels[(y * width + x) * channels +
/// c].
template <class T>
struct Image {
  int width = 0, height = 0, channels = 1;
  std::vector<T> pixels;

  Image() = default;
  Image(int w, int h, int c, T fill = T{})
      : width(w), height(h), channels(c), pixels(std::size_t(w) * h * c, fill) {}
  bool empty() const { return pixels.empty(); }
  T& at(int x, int y, int c = 0) { return pixels[(std::size_t(y) * width + x) * channels + c]; }
  const T& at(int x, int y, int c = 0) const {
    return pixels[(std::size_t(y) * width + x) * channels + c];
  }
};

/// SHA-256 of raw bytes, lower-case hex.
std::string sha256_hex(std::span<const std::uint8_t> bytes);
template <class T>
std::string sha256_hex(const Image<T>& img) {
  return sha256_hex(std::span<const std::uint8_t>(
      reinterpret_cast<const std::uint8_t*>(img.pixels.data()), img.pixels.size() * sizeof(T)));
}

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

// ---------------------------------------------------------------------------------------------
// Image and file output. Every writer writes to "<path>.tmp-<pid>" in the same folder and renames
// it over `path` only when complete, so a failure never leaves a half-written file. Errors
// throw Error naming the file.

/// 8-bit PNG with 1, 3 or 4 channels.
void write_png(const std::filesystem::path& path, const Image<std::uint8_t>& img);
/// 16-bit single-channel PNG (instance and object ids).
void write_png16(const std::filesystem::path& path, const Image<std::uint16_t>& img);
/// OpenEXR, float32, 1 channel named "Z" (depth) or 3 channels "R,G,B".
void write_exr(const std::filesystem::path& path, const Image<float>& img);
/// Reads an image as 8-bit / 16-bit / float (any format OpenImageIO reads). Throws Error.
Image<std::uint8_t> read_image8(const std::filesystem::path& path);
Image<std::uint16_t> read_image16(const std::filesystem::path& path);
Image<float> read_imagef(const std::filesystem::path& path);
/// Writes bytes atomically (temporary then rename).
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);
/// A distinct, stable colour for an id (0 = black), for colour-coded id images.
std::array<std::uint8_t, 3> id_colour(std::uint32_t id);
/// Colour-codes an id image for people to look at.
Image<std::uint8_t> colourise_ids(const Image<std::uint16_t>& ids);

// ---------------------------------------------------------------------------------------------
// Scene model

/// A camera in the OpenCV pinhole convention (see the top of this file). Distortion is zero in
/// synthetic images; the coefficients are kept for calibration output (k1 k2 p1 p2 k3).
struct Camera {
  std::string id;
  int width = 640, height = 480;       ///< pixels, > 0
  double fx = 500, fy = 500;           ///< focal lengths in pixels, > 0
  double cx = 319.5, cy = 239.5;       ///< principal point in pixels
  glm::dmat3 R{1.0};                   ///< world-to-camera rotation (orthonormal, det +1)
  glm::dvec3 t{0.0};                   ///< world-to-camera translation, metres
  double near = 0.05;                  ///< near plane distance along the optical axis, metres, > 0
  std::array<double, 5> distortion{};  ///< OpenCV k1 k2 p1 p2 k3, zero for synmov images

  /// Camera centre in world coordinates, metres.
  glm::dvec3 centre() const;
  /// Same view at another resolution: K scaled so the field of view is unchanged.
  Camera resized(int new_width, int new_height) const;
  /// Sets R and t to look from `eye` at `target` (world metres, +z up): the camera's x is
  /// right, y image-down, z forward. Throws Error when target is within kLookAtMinDistance of
  /// eye or the view is within kLookAtMinSine of straight up or down (no "right").
  void look_at(const glm::dvec3& eye, const glm::dvec3& target);
  /// World point to camera frame.
  glm::dvec3 to_camera(const glm::dvec3& world) const { return R * world + t; }
  /// Clip coordinates of a world point (see the top of this file), in double.
  glm::dvec4 to_clip(const glm::dvec3& world) const;
  /// The 4x4 clip-from-world matrix (column-major, glm convention), in double.
  glm::dmat4 clip_from_world() const;
};

/// Camera::look_at refuses a target closer than this to the eye, metres.
inline constexpr double kLookAtMinDistance = 1e-6;
/// ... and a view direction whose angle to +z has a sine below this, 1.
inline constexpr double kLookAtMinSine = 1e-6;

/// Point light. Irradiance contribution at distance d: intensity / (constant + linear d +
/// quadratic d^2), times the Lambert cosine.
struct PointLight {
  std::string id;
  glm::dvec3 position{0.0};   ///< world, metres
  glm::vec3 intensity{1.0f};  ///< linear RGB, >= 0
  float constant = 1.0f;      ///< attenuation, >= 0; constant + linear + quadratic > 0
  float linear = 0.0f;        ///< per metre
  float quadratic = 0.0f;     ///< per square metre
};

struct Room {
  std::string id;
  std::vector<glm::dvec2> polygon;  ///< floor outline, metres, counter-clockwise seen from +z
  glm::vec3 floor_albedo{0.6f};
  glm::vec3 wall_albedo{0.8f};
  glm::vec3 ceiling_albedo{0.9f};
};

/// A door is a gap in the wall that contains `at`: width along the wall, height from the floor.
struct Door {
  std::string id;
  glm::dvec2 at{0.0};   ///< centre of the opening on the wall line, metres
  double width = 1.2;   ///< metres, > 0
  double height = 2.2;  ///< metres, (0, wall height]
};

struct FloorPlan {
  std::vector<Room> rooms;
  std::vector<Door> doors;
  double wall_height = 3.0;     ///< metres
  double wall_thickness = 0.2;  ///< metres; walls are centred on the room edges
};

enum class ExhibitKind { Pedestal, Painting };

/// An exhibit. A pedestal is a box standing on the floor, centred at `at`, footprint `size`
/// (x, y extents before `yaw`), `height` tall. A painting hangs on the wall through `at`, facing
/// into `room`; `size` is (width, height) and `height` is the height of its centre.
struct Exhibit {
  std::string id;
  ExhibitKind kind = ExhibitKind::Pedestal;
  std::vector<std::string> labels;  ///< descriptive labels; group tastes are keyed by label
  std::string room;                 ///< id of the room it stands in / faces
  glm::dvec2 at{0.0};               ///< metres
  glm::dvec2 size{0.6, 0.6};        ///< metres
  double height = 1.0;              ///< metres
  double yaw = 0.0;                 ///< radians about +z (pedestals)
  glm::vec3 albedo{0.7f, 0.6f, 0.5f};
};

enum class VisitStrategy { Casual, TimeLimited, Planned };

/// A group of visitors (simulated by crowd/; parsed and validated by lib).
struct VisitorGroup {
  std::string id;
  int size = 1;                          ///< visitors, >= 1
  std::map<std::string, double> tastes;  ///< label -> weight in [0, 1]
  VisitStrategy strategy = VisitStrategy::Casual;
  double entry_time = 0.0;     ///< seconds, >= 0
  std::string entry_door;      ///< door id
  double time_budget = 600.0;  ///< seconds, > 0
  double speed = 1.2;          ///< leader speed v_l, metres per second, > 0
};

/// A person placed by the scene file at a fixed pose (until the crowd moves people).
struct PersonPlacement {
  std::string id;
  glm::dvec2 at{0.0};        ///< metres
  double heading = 0.0;      ///< radians about +z, 0 = facing +x
  glm::dvec2 velocity{0.0};  ///< metres per second, world frame
};

struct Scene {
  std::string name;
  std::string source;  ///< file it was loaded from, or "<built-in museum>"
  std::uint64_t seed = 1;
  double fps = 25.0;         ///< frames per second, > 0
  glm::vec3 ambient{0.05f};  ///< linear RGB ambient term, >= 0
  FloorPlan plan;
  std::vector<Exhibit> exhibits;
  std::vector<PointLight> lights;
  std::vector<Camera> cameras;
  std::vector<VisitorGroup> groups;
  std::vector<PersonPlacement> people;

  const Camera* find_camera(std::string_view id) const;
};

/// Parses and validates a scene. Throws SceneError naming `source_name`, the JSON path and the
/// problem (unknown key, wrong type, non-finite number, self-intersecting room, fx <= 0, door
/// not on a wall, ...).
Scene parse_scene(std::string_view json_text, std::string_view source_name);
/// Reads and parses a scene file. Throws SceneError (also when the file cannot be read).
Scene load_scene(const std::filesystem::path& path);
/// The built-in museum (scenes/museum.json, embedded at build time).
Scene builtin_museum();
std::string_view builtin_museum_json();

// ---------------------------------------------------------------------------------------------
// Geometry

/// Surface description shared by both backends. Texture sampling, if any, is nearest-texel
/// with repeat wrap, texel (i, j) covering uv [i/w, (i+1)/w) x [j/h, (j+1)/h), row 0 at v = 0.
struct Material {
  glm::vec3 albedo{0.7f};  ///< linear RGB in [0, 1]
  int texture = -1;        ///< index into StaticGeometry::textures, or -1; multiplies albedo
};

/// Triangle mesh in world coordinates. Triangles are counter-clockwise seen from the side the
/// normal points to (outside).
struct Mesh {
  std::string name;
  std::vector<glm::vec3> positions;  ///< world, metres
  std::vector<glm::vec3> normals;    ///< unit, per vertex
  std::vector<glm::vec2> uvs;        ///< per vertex, or empty
  std::vector<std::uint32_t> indices;
  int material = 0;               ///< index into the material table it is drawn with
  std::uint16_t object_id = 0;    ///< static object id, 0 = none
  std::uint16_t instance_id = 0;  ///< person id, 0 = not a person
};

/// What the floor plan and exhibits turn into: the static world, built once per scene.
struct StaticGeometry {
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<Image<std::uint8_t>> textures;          ///< sRGB8, 3 channels
  std::map<std::uint16_t, std::string> object_names;  ///< object id -> "room/r1/floor", ...
};

/// Builds walls (with door openings and lintels), floors, ceilings, pedestals and paintings.
/// Deterministic: the same scene gives the same triangles in the same order.
StaticGeometry build_static_geometry(const Scene& scene);

// ---------------------------------------------------------------------------------------------
// Draw list: everything that is not rasterization, computed once on the CPU and handed to both
// backends so they can only differ in how they rasterize and shade.

/// Per-vertex input of the rasterizer. `clip` is float, computed from double and rounded once.
struct DrawVertex {
  glm::vec4 clip;    ///< clip coordinates (see top of file)
  glm::vec3 world;   ///< world position, metres (for shading)
  glm::vec3 normal;  ///< world unit normal
  glm::vec2 uv;
};

/// A run of triangles sharing material and ids, drawn in list order.
struct DrawBatch {
  std::uint32_t first_index = 0, index_count = 0;  ///< into DrawList::indices, multiple of 3
  int material = 0;
  std::uint16_t object_id = 0;
  std::uint16_t instance_id = 0;
};

struct ShadingLight {
  glm::vec3 position;     ///< world, metres
  glm::vec3 intensity;    ///< linear RGB
  glm::vec3 attenuation;  ///< constant, linear, quadratic
};

/// A frame's draw list for one camera. Submission order is the batch order then index order;
/// both backends draw in exactly that order (depth test less-than: the first of equal depths
/// wins).
struct ShadowVolumes;

struct DrawList {
  int width = 0, height = 0;
  float near = 0.05f;
  std::vector<DrawVertex> vertices;
  std::vector<std::uint32_t> indices;
  std::vector<DrawBatch> batches;
  std::vector<Material> materials;
  const std::vector<Image<std::uint8_t>>* textures = nullptr;  ///< may be null when none used
  glm::vec3 ambient{0.0f};
  std::vector<ShadingLight> lights;
  /// Shadow volumes of this frame (build_shadow_volumes), or null for no shadows. Not owned;
  /// must outlive every render of the list. Its light indices refer to `lights`.
  const ShadowVolumes* shadows = nullptr;
};

/// Builds the draw list for one camera: static geometry then dynamic meshes, meshes whose
/// bounding box lies wholly outside the view frustum skipped. Dynamic meshes use materials
/// appended after the static ones (dynamic_materials) so a mesh's `material` indexes
/// static.materials.size() + i for dynamic material i. Throws Error on a non-finite vertex.
DrawList make_draw_list(const Scene& scene, const StaticGeometry& statics,
                        std::span<const Mesh> dynamic, std::span<const Material> dynamic_materials,
                        const Camera& camera);

// ---------------------------------------------------------------------------------------------
// Rendering

/// Output channels; each is computed only when requested.
enum Channel : std::uint32_t {
  kChannelRgb = 1u << 0,       ///< 8-bit sRGB, 3 channels
  kChannelDepth = 1u << 1,     ///< float32 metres along the optical axis, +inf where empty;
                               ///< also fills window_depth (24-bit GL depth, 0xffffff empty)
  kChannelInstance = 1u << 2,  ///< uint16 person id, 0 = none
  kChannelObject = 1u << 3,    ///< uint16 static object id, 0 = none
  kChannelShadow = 1u << 4,    ///< uint16 bit mask of blocked lights (bit l = light l, l < 16)
                               ///< and uint16 id of the person casting it (docs/shadows.md)
  kChannelLabels = 1u << 5,    ///< uint8 CDnet 2014 labels (0, 50, 85, 170, 255)
};
using ChannelMask = std::uint32_t;
/// Parses "rgb,depth,instance,object,shadow,labels". Throws Error on an unknown name.
ChannelMask parse_channels(std::string_view list);

struct RenderOptions {
  ChannelMask channels = kChannelRgb;
  int threads = 1;  ///< worker threads, >= 1; output does not depend on it
  /// Labels channel: mark a one-pixel band (170) outside every person boundary.
  bool label_boundary_band = false;
  /// Labels channel: region of interest; pixels outside it are labelled 85. Either a mask of
  /// the frame's size (non-zero = inside), or the rectangle [x0, x1) x [y0, y1) (row 0 top),
  /// used when x1 > x0. Neither given: the whole frame is the region.
  const Image<std::uint8_t>* roi_mask = nullptr;
  std::array<int, 4> roi_rect{0, 0, 0, 0};
};

struct FrameBuffers {
  Image<std::uint8_t> rgb;            ///< 3 channels
  Image<float> depth;                 ///< metres
  Image<std::uint32_t> window_depth;  ///< round(d * 0xffffff), 24 bits
  Image<std::uint16_t> instance;
  Image<std::uint16_t> object;
  Image<std::uint16_t> shadow;           ///< bit l set: light l blocked (kChannelShadow)
  Image<std::uint16_t> shadow_instance;  ///< person whose shadow it is, 0 = none (kChannelShadow)
  Image<std::uint8_t> labels;            ///< CDnet 2014 labels (kChannelLabels)
};

/// A render backend. Implementations: raster (software) and gl_backend (OSMesa).
class Renderer {
 public:
  virtual ~Renderer() = default;
  virtual std::string_view name() const = 0;
  /// Renders a draw list. Throws Error on invalid input; never returns partial buffers.
  virtual FrameBuffers render(const DrawList& list, const RenderOptions& options) = 0;
};

// ---------------------------------------------------------------------------------------------
// Oracle: ground truth derived from the rendered id channels.

/// Axis-aligned box of the visible pixels of one id, in pixels: [x0, x1) x [y0, y1), row 0 top.
struct IdBox {
  std::uint16_t id = 0;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  std::int64_t pixels = 0;  ///< number of visible pixels with this id
};

/// Boxes of every non-zero id present in `ids`, sorted by id.
std::vector<IdBox> visible_boxes(const Image<std::uint16_t>& ids);

// ---------------------------------------------------------------------------------------------
// Shading (the same definition in both backends; docs/shading.md)
//
// colour = albedo * texture * (ambient + sum_l contribution_l), clamped to [0, 1], then sRGB.
// contribution_l = intensity_l * max(0, dot(n, L)) / (c + l d + q d^2), L = unit vector from the
// surface point to the light, d its distance; n is flipped to face the camera when it faces
// away (two-sided lighting). All in float, evaluated per pixel from perspective-correct
// interpolated world position and normal (normal renormalised).

// ---------------------------------------------------------------------------------------------
// Shadows (docs/shadows.md): stencil shadow volumes with an infinite far plane and depth-fail
// counting, built once on the CPU so that both backends rasterize the same volume triangles.

/// Lights beyond this many (in DrawList::lights order) cast no shadows: the shadow channel is a
/// 16-bit mask.
inline constexpr int kMaxShadowLights = 16;
/// A light reaches a caster when its largest intensity component, attenuated at the distance
/// from the light to the caster's bounding box, is at least this irradiance (linear units;
/// about a tenth of the smallest sRGB step above black for albedo 1).
inline constexpr float kShadowReachIrradiance = 1.0f / 32768.0f;

/// A caster prepared for shadow volumes and ray casts: vertices welded by exact position.
struct ShadowCaster {
  std::string name;
  std::uint16_t instance_id = 0;
  std::vector<glm::dvec3> positions;     ///< welded, world metres
  std::vector<glm::vec4> clip;           ///< clip coordinates as make_draw_list computes them
  std::vector<std::uint32_t> indices;    ///< into `positions`, counter-clockwise seen from outside
  std::vector<std::uint32_t> neighbour;  ///< per triangle edge (3 t + e): adjacent triangle
  glm::dvec3 lo{0.0}, hi{0.0};           ///< bounding box, world metres
  /// Bounding boxes of consecutive groups of kShadowRayGroup triangles (ray-cast culling).
  std::vector<glm::dvec3> group_lo, group_hi;
};
inline constexpr int kShadowRayGroup = 32;

/// Counts of one frame's shadow work.
struct ShadowStats {
  int lights = 0;                     ///< lights considered (at most kMaxShadowLights)
  int casters = 0;                    ///< casters prepared
  int volumes_drawn = 0;              ///< (light, caster) volumes emitted
  int volumes_out_of_reach = 0;       ///< skipped: caster beyond the light's reach
  int volumes_outside_view = 0;       ///< skipped: the volume (within reach) misses the frustum
  std::int64_t volume_triangles = 0;  ///< triangles emitted (caps and sides)
};

/// The shadow volumes of one frame. `volumes` holds clip-space triangles only (world, normal
/// and uv are zero; one dummy material); its batch b is the volume set of light
/// `light_of_batch[b]` (index into DrawList::lights), batches in light order.
struct ShadowVolumes {
  Camera camera;
  std::vector<ShadingLight> lights;  ///< copy of the draw list's lights
  std::vector<ShadowCaster> casters;
  DrawList volumes;
  std::vector<int> light_of_batch;
  /// Per light (index into lights): casters whose volume was drawn.
  std::vector<std::vector<std::uint32_t>> drawn;
  /// Per light: silhouette edges of the drawn volumes (world metres), for agreement checks.
  std::vector<std::vector<std::array<glm::dvec3, 2>>> silhouettes;
  ShadowStats stats;
};

/// Builds the shadow volumes of `casters` (every mesh given casts shadows; typically the
/// dynamic meshes, including those outside the view) from the first kMaxShadowLights `lights`
/// seen by `camera`. Throws Error naming the mesh when a caster is not a closed, consistently
/// oriented 2-manifold after welding equal positions (every edge in exactly two triangles,
/// traversed in opposite directions), or has a non-finite vertex.
ShadowVolumes build_shadow_volumes(std::span<const Mesh> casters,
                                   std::span<const ShadingLight> lights, const Camera& camera);

/// World point of pixel (x, y) (row 0 top) at metric depth `z` (metres along the optical axis).
glm::dvec3 back_project(const Camera& camera, int x, int y, double z);

/// Which of the lights are blocked for world point `p` by the casters of `shadows` whose
/// volume was drawn (exact ray/triangle tests in double, segment from p to the light, ignoring
/// hits closer than kShadowRayOffset to p). `nearest_instance` (may be null) receives the
/// instance id of the blocker nearest to p over all blocked lights (0 if none). Only the lights
/// whose bit is set in `lights` are cast to.
std::uint16_t ray_cast_shadow(const ShadowVolumes& shadows, const glm::dvec3& p,
                              std::uint16_t* nearest_instance = nullptr,
                              std::uint16_t lights = 0xffffu);
/// Moller-Trumbore in double: the parameter s of the point p + s d where the line meets
/// triangle (a, b, c) (either side), or +inf when it misses it or is parallel to its plane. The
/// test ray_cast_shadow uses, for callers that check or explain its answers.
double segment_triangle(const glm::dvec3& p, const glm::dvec3& d, const glm::dvec3& a,
                        const glm::dvec3& b, const glm::dvec3& c);
/// Hits this close to the surface point (metres) are the surface itself (depth quantisation).
inline constexpr double kShadowRayOffset = 2.0e-3;

/// A pixel is labelled shadow (50) only where the people's shadow takes away at least this
/// share of the light that can reach the surface point: the blocked lights' unoccluded upper
/// bound of irradiance (Lambert cosine taken as 1, largest RGB component, attenuated at the
/// point's distance) over the ambient term plus the same bound summed over every light. A
/// person blocking only a faint distant light (seen through a door, say) does not darken the
/// surface visibly, and the ground truth does not call it shadow; the shadow channel's mask
/// still records every blocked light.
inline constexpr double kShadowLabelMinShare = 0.1;

/// Shared post-pass of both backends: from the frame's metric depth, instance ids and stencil
/// shadow mask, fills fb.shadow_instance (kChannelShadow) and fb.labels (kChannelLabels; the
/// shadow label follows kShadowLabelMinShare).
/// `depth`, `instance`, `mask` are of the frame's size.
void finish_shadow_channels(const DrawList& list, const RenderOptions& options,
                            const Image<float>& depth, const Image<std::uint16_t>& instance,
                            const Image<std::uint16_t>& mask, FrameBuffers& fb);

/// Agreement of a stencil shadow mask with ray casts on every `stride`-th pixel in x and y.
struct ShadowAgreement {
  std::int64_t sampled = 0;       ///< (pixel, light) pairs with a surface
  std::int64_t disagree = 0;      ///< stencil and ray cast differ
  std::int64_t disagree_far = 0;  ///< ... with the ray farther than `edge_distance` from
                                  ///< every silhouette edge of that light
};
ShadowAgreement compare_shadow_mask(const ShadowVolumes& shadows, const Image<float>& depth,
                                    const Image<std::uint16_t>& mask, int stride,
                                    double edge_distance);

}  // namespace synmov
