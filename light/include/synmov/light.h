// synmov light: the static light bake (paper Section 2, precomputed lightmaps) and the per-frame
// light factors of moving meshes (docs/lighting.md).
//
// bake_static_light splits every static mesh into planar charts and stores per texel which of
// the first kMaxBakedLights lights reach it (static shadows, closed rooms stay dark) and one
// diffuse bounce of indirect irradiance. The renderers sample the charts bilinearly
// (docs/shading.md, "Colour"). People (chart -1 meshes) get a light factor per light and an
// indirect term from LightBakeScene::light_mesh, once per frame.
//
// Determinism: every texel is computed by one worker from its own seeded sample set, sums run
// in double in a fixed order, and rays go through synmov::RayScene (Embree picks the
// triangle, double code computes the rest): the bake gives the same bytes for any thread count
// and on any x86-64 CPU.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "synmov/lib.h"
#include "synmov/rays.h"

namespace synmov {

// ---------------------------------------------------------------------------------------------
// Limits (BakeOptions are checked against these by validate_bake_options)

inline constexpr double kMinTexelSize = 1.0e-3;  ///< metres
inline constexpr double kMaxTexelSize = 100.0;   ///< metres
inline constexpr int kMaxBounceRays = 65536;     ///< per texel
inline constexpr int kMaxBakeThreads = 256;
/// Total texels over all charts (about 14 bytes each in memory and in the cache file).
inline constexpr std::int64_t kMaxBakeTexels = std::int64_t(1) << 26;
// A chart is at most kMaxImageSide (synmov/scene/camera.h) texels on a side: a bigger plane
// is refused with a message naming the mesh and the texel size that would fit.

/// Two triangles of one mesh share a chart when their unit normals differ by at most this in
/// every component (~0.006 degrees)...
inline constexpr double kPlaneNormalTolerance = 1.0e-4;
/// ...and every vertex of the second lies within this distance of the first's plane, metres.
inline constexpr double kPlaneOffsetTolerance = 1.0e-4;
/// Texel points are lifted this far off their surface, along the chart normal, before rays
/// leave them, so that a ray does not hit the surface it starts on. Metres; well above float
/// rounding at museum coordinates (~2e-6 m at 30 m) and below any gap the geometry has.
inline constexpr double kSurfaceOffset = 1.0e-3;
/// Bounce rays (and the downward probe of light_mesh) end at this distance, metres.
inline constexpr double kMaxRayDistance = 1.0e5;
/// Bumped whenever a change of the bake changes its output: part of the cache key.
inline constexpr std::uint32_t kBakeFormatVersion = 2;
/// Key of the per-texel bounce-sample streams (RandomStream(kBakeSeed, texel, stream)): the
/// bake depends on the geometry and the lights, not on the scene seed.
inline constexpr std::uint64_t kBakeSeed = 0x6c696768746d6170ull;  // "lightmap"
/// Stream of the bounce rotation.
inline constexpr StreamPurpose kLightBounceStream = StreamPurpose::LightBounce;

struct BakeOptions {
  double texel_size = 0.25;  ///< metres, in [kMinTexelSize, kMaxTexelSize]
  int bounce_rays =
      64;           ///< cosine-weighted gather rays per texel, [0, kMaxBounceRays]; 0 = no indirect
  int threads = 1;  ///< [1, kMaxBakeThreads]; never changes the result
};

/// Throws Error naming the bad field.
void validate_bake_options(const BakeOptions& options);

// ---------------------------------------------------------------------------------------------
// The bake

/// The static geometry with every static mesh split into planar charts (docs/lighting.md):
/// mesh k of the input becomes its planar groups, in order of their first triangle, each an
/// output mesh with `chart` = its index into `charts`, per-vertex `lightmap` coordinates in
/// texel units and the input's name, material, object_id, instance_id, normals and uvs.
/// Zero-area triangles are dropped (they cover no pixel). `charts` holds the baked
/// visibility of lights 0..15 and the one-bounce indirect irradiance per texel; `texel_size`
/// is options.texel_size. Throws Error on bad options, on bad geometry (an index beyond the
/// vertices, a non-finite position) and on a chart or a total beyond the limits.
StaticGeometry bake_static_light(const Scene& scene, const StaticGeometry& statics,
                                 const BakeOptions& options);

/// What bake_static_light_cached did.
struct CachedBake {
  StaticGeometry geometry;  ///< as bake_static_light returns it
  bool loaded = false;      ///< true: read from the cache file, no rays cast
  std::string key;          ///< sha256 (hex) of everything that determines the bake
  std::string file;         ///< the cache file used, empty without a cache
  /// Why the cache was not used or not written ("no cache file", "truncated", "checksum
  /// mismatch", "could not write ...", ...); empty when it was loaded or written.
  std::string note;
};

/// bake_static_light with a file cache in `cache_dir` (created if missing; "" = no cache).
/// The key is the sha256 of the bake format version, the options (not the thread count), the
/// lights (position, intensity, attenuation, radius), the materials' albedos and every mesh's
/// positions, indices and material. A missing, truncated, corrupt or mismatching file is
/// ignored and the scene rebaked (the reason in `note`); a new file is written to a temporary
/// name and renamed, so readers never see half a file. Failing to write only sets `note`.
CachedBake bake_static_light_cached(const Scene& scene, const StaticGeometry& statics,
                                    const BakeOptions& options, std::string_view cache_dir);

/// $SYNMOV_CACHE_DIR, else $XDG_CACHE_HOME/synmov, else $HOME/.cache/synmov, else "" (no cache).
std::string default_light_cache_dir();

/// The cache key bake_static_light_cached uses (hex sha256).
std::string bake_cache_key(const Scene& scene, const StaticGeometry& statics,
                           const BakeOptions& options);

// ---------------------------------------------------------------------------------------------
// Per frame: light for meshes that move (people)

/// At most this many vertices of a mesh are sampled by light_mesh (rays per light per mesh).
inline constexpr int kDynamicSampleVertices = 8;

/// The baked statics and their ray scene, built once per scene and then shared by every frame.
/// All const members are thread-safe.
class LightBakeScene {
 public:
  /// `baked` as bake_static_light (or the cache) returned it for `scene`; the lights are
  /// copied from `scene`.
  LightBakeScene(const Scene& scene, StaticGeometry baked);
  ~LightBakeScene();
  LightBakeScene(const LightBakeScene&) = delete;
  LightBakeScene& operator=(const LightBakeScene&) = delete;

  const StaticGeometry& geometry() const { return geometry_; }
  const RayScene& rays() const { return *rays_; }
  const std::vector<PointLight>& lights() const { return lights_; }

  /// Sets mesh.light_factor[l] (l < min(lights, 16); the rest 1) to the share of up to
  /// kDynamicSampleVertices vertices (indices floor(k n / N), k < N) whose segment to light l
  /// (from kSurfaceOffset towards the light, so that feet on the floor count) is unblocked by
  /// the statics and shorter than its radius, and mesh.indirect to the bilinear
  /// baked indirect of the first static surface straight below the centre of the mesh's
  /// bounding box (0 if nothing is below or that surface has no chart). Leaves the mesh's chart
  /// and geometry alone. Costs N x lights + 1 rays; thread-safe (call per mesh from any thread).
  void light_mesh(Mesh& mesh) const;

  /// Reference evaluators (slow; tests and benchmarks). Direct irradiance at surface point p
  /// with unit normal n, lights 0..15 with an exact visibility ray each from p + kSurfaceOffset n
  /// (lights beyond 16 unoccluded), the docs/shading.md per-light formula in double.
  glm::dvec3 direct_reference(glm::dvec3 p, glm::dvec3 n) const;
  /// One-bounce indirect at p, n with `rays` cosine-weighted rays of stream `seed`, the direct
  /// irradiance at each hit evaluated with exact visibility rays (direct_reference).
  glm::dvec3 indirect_reference(glm::dvec3 p, glm::dvec3 n, int rays, std::uint64_t seed) const;
  /// The direct irradiance the renderers get from the charts at point p of chart c (lightmap
  /// coordinate lm, texel units) with normal n: docs/shading.md with V[l] the bilinear
  /// visibility, evaluated in double.
  glm::dvec3 direct_baked(int chart, glm::vec2 lm, glm::dvec3 p, glm::dvec3 n) const;
  /// Lightmap coordinate (texel units) of point p on ray-scene triangle `tri` (barycentric).
  glm::vec2 lightmap_at(std::uint32_t tri, glm::dvec3 p) const;
  /// Mesh of geometry() that ray-scene triangle `tri` belongs to.
  int triangle_mesh(std::uint32_t tri) const { return tri_mesh_.at(tri); }

 private:
  std::vector<PointLight> lights_;
  StaticGeometry geometry_;
  std::unique_ptr<RayScene> rays_;
  std::vector<int> tri_chart_;            // ray-scene triangle -> chart
  std::vector<int> tri_mesh_;             // ray-scene triangle -> mesh of geometry_
  std::vector<std::uint32_t> tri_first_;  // ray-scene triangle -> first index in its mesh
};

/// LightBakeScene::light_mesh as a free function (for world/).
inline void light_dynamic_mesh(const LightBakeScene& light, Mesh& mesh) {
  light.light_mesh(mesh);
}

/// The bilinear sample of docs/shading.md at lightmap coordinate lm (texel units), in float and
/// in its operation order: visibility weights V[l] (l < 16) and the indirect irradiance.
struct ChartSample {
  std::array<float, kMaxBakedLights> visibility{};
  glm::vec3 indirect{0.0f};
};
ChartSample sample_chart(const LightmapChart& chart, glm::vec2 lm);

}  // namespace synmov
