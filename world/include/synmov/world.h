// world/: what a frame of a scene contains and how a camera sees it, the same for the command
// line (`synmov render`), the golden checks and library users.
//
// Units and time: metres, world z up (lib/scene); frame f shows time f / scene.fps seconds.
// People: the scene's visitor groups (crowd/, simulated from frame 0 with steps of 1 / fps) and
// its fixed placements (characters/, each walking at its constant velocity). Ids: the crowd's
// members are 1..N (N = the sum of the group sizes), placed people take N+1, N+2, ... in scene
// order, so every person's id is stable and unique; it is the instance id of their meshes.
// Without crowd/ (configured with SYNMOV_WITH_EMBREE=OFF) a World shows placed people only and
// visitor_groups_simulated() says so; everything else is the same.
//
// Cost: the people are a simulation stepped forward, so a World remembers the last frame it
// produced. Asking for a later frame costs one step per frame in between; asking for an earlier
// one restarts from frame 0. Results do not depend on the order of requests or on threads.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "synmov/lib.h"

namespace synmov {

/// The people of one frame: world-space posed meshes, one or more per person, with their
/// materials (mesh.material indexes dynamic_materials; mesh.instance_id is the person's id).
struct FrameContent {
  int frame = 0;      ///< frame index, >= 0
  double time = 0.0;  ///< seconds, frame / fps
  std::vector<Mesh> dynamic;
  std::vector<Material> dynamic_materials;
};

struct WorldOptions {
  bool people = true;  ///< pose people; false: every frame is the static world only
  int threads = 1;     ///< crowd and bake workers, >= 1; results do not depend on it
  /// Skip what a camera cannot see: rooms behind walls (cells and portals), shadow volumes of
  /// lights that reach nothing drawn, casters beyond a light's radius. Every skip is exact: a
  /// culled frame equals the unculled one on every pixel of every channel (golden check).
  bool cull = true;
  /// Lightmap texel side, metres (docs/lighting.md). 0: no bake (every light reaches every
  /// surface, static objects cast no shadows; also what a build without Embree does).
  double texel_size = 0.25;
  /// Where baked lightmaps are kept between runs: "" none; "default" = $SYNMOV_CACHE_DIR, else
  /// $XDG_CACHE_HOME/synmov, else $HOME/.cache/synmov.
  std::string bake_cache = "default";
};

/// A scene made ready to render frame by frame. Not copyable or movable: draw lists it makes
/// point into its static geometry (textures), so they are valid while the World lives.
class World {
 public:
  /// Copies `scene`, builds its static geometry (throws SceneError as build_static_geometry
  /// does). People are simulated lazily, at the first people_at().
  explicit World(const Scene& scene, WorldOptions options = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const Scene& scene() const { return scene_; }
  /// The static world, baked when light_baked().
  const StaticGeometry& statics() const;
  /// False when the scene has visitor groups that this build cannot simulate (no crowd/).
  bool visitor_groups_simulated() const;
  /// True when the static light is baked (texel_size > 0 and a build with Embree).
  bool light_baked() const { return !statics().charts.empty(); }
  /// Per room (FloorPlan::rooms), 1 when `camera` may see into it (cells and portals; all 1
  /// when culling is off).
  std::vector<std::uint8_t> visible_rooms(const Camera& camera) const;

  /// The people at frame `frame` (>= 0; see the cost note above).
  FrameContent people_at(int frame);

  /// Statics and `content`'s people as seen by `camera` (any size; see Camera::resized).
  DrawList draw_list(const FrameContent& content, const Camera& camera) const;
  /// The people's shadow volumes for `list` (made by draw_list with `camera`): every person
  /// mesh casts, from the list's lights (docs/shadows.md). Throws Error naming the mesh when
  /// a person mesh is not a closed 2-manifold.
  ShadowVolumes shadow_volumes(const FrameContent& content, const DrawList& list,
                               const Camera& camera) const;
  /// The frame exactly as `synmov render` writes it: draw list, shadow volumes when a channel
  /// needs them (rgb, shadow, labels), rendered by `renderer` with `options`.
  FrameBuffers render(Renderer& renderer, const FrameContent& content, const Camera& camera,
                      const RenderOptions& options) const;
  /// people_at(frame), then render.
  FrameBuffers render(Renderer& renderer, int frame, const Camera& camera,
                      const RenderOptions& options);

 private:
  struct People;
  struct Light;
  Scene scene_;
  WorldOptions options_;
  PlanLayout layout_;
  StaticGeometry statics_;  ///< unbaked statics (empty once light_ holds the baked ones)
  std::vector<std::vector<int>> mesh_rooms_;  ///< per static mesh (cells.h mesh_rooms)
  std::unique_ptr<Light> light_;              ///< lights people (null without a bake)
  std::unique_ptr<People> people_;
};

}  // namespace synmov
