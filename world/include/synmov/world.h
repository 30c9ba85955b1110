// world/: what a frame of a scene contains and how a camera sees it, the same for the command
// line (`synmov render`), the golden checks and library users.
//
// Units and time: metres, world z up (lib/scene); frame f shows time f / scene.fps seconds.
// People: the scene's visitor groups (crowd/, simulated from frame 0 with steps of 1 / fps) and
// its placements (characters/: standing, walking straight at a velocity until a wall stops
// them, or patrolling a route routed on the floor plan; synmov/scene/plan_router.h). Ids: the
// crowd's members are 1..N (N = the sum of the group sizes), placed people take N+1, N+2, ... in
// scene order, so every person's id is stable and unique; it is the instance id of their meshes.
// Without crowd/ (configured with SYNMOV_WITH_EMBREE=OFF) a World shows placed people only and
// visitor_groups_simulated() says so; everything else is the same.
//
// Cost: the people are a simulation stepped forward, so a World remembers the last frame it
// produced. Asking for a later frame costs one step per frame in between; asking for an earlier
// one restarts from frame 0. Results do not depend on the order of requests or on threads.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "synmov/lib.h"

namespace synmov {

struct CharacterInput;  // synmov/characters.h

/// What a person is in the scene: a member of a visitor group (crowd/, led by the group's
/// invisible leader) or a person the scene file places (characters/, no leader).
enum class PersonRole { Visitor, Placed };

/// One person of a frame as seen from outside: the truth behind an instance id.
struct PersonState {
  std::uint16_t id = 0;  ///< instance id >= 1, stable for the whole sequence
  PersonRole role = PersonRole::Visitor;
  int group = -1;      ///< visitors: index into Scene::groups; placed: -1
  int placement = -1;  ///< placed: index into Scene::people; visitors: -1
  /// Floor point under the person's centre (their ground contact), world metres, z = 0.
  glm::dvec2 position{0.0};
  glm::dvec2 velocity{0.0};  ///< metres per second, world frame
  double heading = 0.0;      ///< radians about +z, 0 = facing +x
  std::string anim;          ///< animation class name ("idle", "walk", ...); "" when not animated
};

/// The people of one frame: world-space posed meshes, one or more per person, with their
/// materials (mesh.material indexes dynamic_materials; mesh.instance_id is the person's id).
struct FrameContent {
  int frame = 0;      ///< frame index, >= 0
  double time = 0.0;  ///< seconds, frame / fps
  std::vector<Mesh> dynamic;
  std::vector<Material> dynamic_materials;
  /// Every person present, sorted by id (the scene's placed people from frame 0 on; visitors
  /// from their group's entry until they leave).
  std::vector<PersonState> people;
};

/// A person's amodal silhouette in one camera: every pixel the person covers with nothing else
/// in the scene, whatever hides them (other people, walls, exhibits), clipped to the image.
struct AmodalMask {
  std::uint16_t id = 0;      ///< person id
  int x0 = 0, y0 = 0;        ///< image pixel of mask(0, 0): the tight box's top-left
  Image<std::uint8_t> mask;  ///< 1 = covered, 0 = not; the tight box of the covered pixels
  std::uint64_t pixels = 0;  ///< covered pixels, >= 1
  /// The silhouette's box unclipped by the image, pixel edges (x0, y0, x1, y1): the extremes of
  /// the person's vertices in front of the camera (Camera::project) widened by half a pixel,
  /// so for a person wholly inside the image it contains the mask's box.
  std::array<double, 4> box{0, 0, 0, 0};
};

/// The file name of frame `frame`'s checkpoint in a checkpoints folder: "frame_NNNNNNNN.ckpt",
/// the frame with at least 8 digits (what `synmov simulate --checkpoint-every` writes and
/// readers of such folders look for; docs/checkpoints.md).
std::string checkpoint_file_name(int frame);

/// A checkpoint found in a checkpoints folder.
struct CheckpointFile {
  int frame = 0;               ///< the frame its name gives
  std::filesystem::path path;  ///< dir / checkpoint_file_name(frame) as it is spelt there
};
/// The checkpoint in folder `dir` with the largest frame <= `frame`, chosen by file name only
/// ("frame_<digits>.ckpt"; other files, temporaries included, are ignored), or none. Throws
/// Error naming `dir` when it is not a readable folder. Whether the file is a good checkpoint
/// of this scene is World::restore_checkpoint's to say.
std::optional<CheckpointFile> latest_checkpoint_at_or_before(const std::filesystem::path& dir,
                                                             int frame);

/// A PTZ camera's pose at one frame (Camera::ptz, synmov/scene/camera.h): radians, zoom factor.
struct PtzState {
  double pan = 0.0, tilt = 0.0, zoom = 1.0;
};

/// An order for a PTZ camera (issue 17: set by a client; the scene's key-frames are orders
/// too). From frame `frame` on, the camera turns toward the given targets at its maximum speeds;
/// an axis not given keeps its current target.
struct CameraCommand {
  std::string camera;          ///< camera id; the camera must have a "ptz" section
  int frame = 0;               ///< >= 0, the frame the order takes effect
  std::optional<double> pan;   ///< radians, within PtzSpec::pan
  std::optional<double> tilt;  ///< radians, within PtzSpec::tilt
  std::optional<double> zoom;  ///< factor, within PtzSpec::zoom
};
/// A character client's order for one person (issue 17). Takes effect at the next frame
/// people_at produces after the call (the frame after people_frame()).
struct PersonCommand {
  std::uint16_t id = 0;  ///< person id (visitor or placed)
  enum class Kind { Goal, Velocity, Release } kind = Kind::Goal;
  glm::dvec2 target{0.0};  ///< Goal: floor point to walk to, world m (routed on the floor
                           ///< plan); Velocity: wished velocity, world m/s; Release: unused
  /// Joint targets, radians relative to the body heading (yaw counter-clockwise seen from
  /// above, head_pitch positive looking down), for as long as the command holds. When any is
  /// given the others are 0; when none is, the joints do what they would (a visitor looks at
  /// the exhibit its group stands at, a placed person's relax).
  std::optional<double> head_yaw;
  std::optional<double> head_pitch;
  std::optional<double> torso_yaw;
};

/// Placed people walk a commanded goal at this speed, m/s (visitors at their preferred speed).
inline constexpr double kDrivenWalkSpeed = 1.2;
/// The largest commanded velocity, m/s (visitors are further capped by the crowd's max_speed).
inline constexpr double kMaxCommandSpeed = 10.0;
/// The largest joint target magnitude a command may give, radians (the Animator clamps the
/// targets to the joint limits; beyond a full turn a number is a mistake).
inline constexpr double kMaxCommandAngle = 6.283185307179586;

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

  /// Statics and `content`'s people as seen by `camera` (any size; see Camera::resized), for
  /// its pinhole model: render() of a camera with distortion builds its list for an
  /// intermediate pinhole camera instead (docs/lens.md).
  DrawList draw_list(const FrameContent& content, const Camera& camera) const;
  /// The people's shadow volumes for `list` (made by draw_list with `camera`): every person
  /// mesh casts, from the list's lights (docs/shadows.md). Throws Error naming the mesh when
  /// a person mesh is not a closed 2-manifold.
  ShadowVolumes shadow_volumes(const FrameContent& content, const DrawList& list,
                               const Camera& camera) const;
  /// The frame exactly as `synmov render` writes it: draw list, shadow volumes when a channel
  /// needs them (rgb, shadow, labels), rendered by `renderer` with `options`. A camera with
  /// distortion gets its lens applied to every channel (docs/lens.md; Error when the lens is
  /// impossible or needs too large an intermediate image).
  FrameBuffers render(Renderer& renderer, const FrameContent& content, const Camera& camera,
                      const RenderOptions& options) const;
  /// Each person of `content` who covers at least one pixel of `camera`'s image, alone: their
  /// amodal masks, sorted by id. One small render per person in view (instance channel only),
  /// so it costs about a ground-truth-only frame per person: ask for it only when needed.
  std::vector<AmodalMask> amodal_masks(Renderer& renderer, const FrameContent& content,
                                       const Camera& camera, int threads = 1) const;
  // Character clients (issue 17). A driven person is seen by the crowd (collision and
  // visibility rays) and never crosses a wall: a visitor keeps the crowd's swept guarantee (its
  // goal is routed on the plan and walked at its preferred speed; a velocity is its pull's
  // steady state), a placed person walks its goal's route (synmov/scene/plan_router.h) at
  // kDrivenWalkSpeed or moves at its velocity through the same swept clip (it stops at a wall
  // and slides along it). Joint targets are the Animator's (clamped to the joint limits,
  // approached at the joints' max rates); a command without them leaves the joints to what
  // they would do. Release gives a visitor back to its group (it follows the group's trail
  // again) and a placed person back to its route: it walks (routed) back to where it left the
  // route and goes on from the point of the route it left, its route running late by the time
  // it was away. Commands are remembered with the frame they take effect at, so a World asked
  // for an earlier frame replays them, and checkpoints hold them and the driven state.

  /// Throws Error naming the field when the id is unknown (or a visitor not present at
  /// people_frame(), or a visitor in a build without crowd/), a number is not finite, a goal is
  /// off the floor plan (outside every room or within kPlacedPersonRadius of a wall, pedestal
  /// or exterior door) or unreachable from where the person is, a speed is above
  /// kMaxCommandSpeed or an angle above kMaxCommandAngle. Driven state is in checkpoints.
  void command_person(const PersonCommand& command);
  /// Ids of persons currently driven by commands (sorted), as of people_frame().
  std::vector<std::uint16_t> driven_people() const;

  /// people_at(frame), then render.
  FrameBuffers render(Renderer& renderer, int frame, const Camera& camera,
                      const RenderOptions& options);

  // PTZ cameras (issue 17; world/src/ptz.cpp, docs/serve.md). A PTZ camera's pose is a pure
  // function of its scene key-frames and the orders given with command_camera: at frame f every
  // axis moves from its frame f-1 value (home at frame -1) toward its target by at most
  // speed / fps (exactly onto it when closer), the targets being those of the key-frames and
  // orders of frames <= f, in order (scene key-frames first, then orders in call order). Not in
  // checkpoints: a restored World has no orders (the serve log is their record).

  /// Adds an order. Throws Error naming the field when the camera is unknown or has no PTZ
  /// head, a number is not finite or outside the camera's limits, the frame is negative, or no
  /// axis is given. An order for a frame already asked of camera_at is allowed: poses are
  /// recomputed from the orders.
  void command_camera(const CameraCommand& command);
  /// The pose of PTZ camera `id` at frame `frame` (>= 0). Cost: one step per frame since the
  /// last call (from frame 0 for an earlier frame or after an order at or before it).
  PtzState ptz_at(std::string_view id, int frame);
  /// Scene camera `id` as it is at frame `frame`: the scene's camera for a fixed one; for a PTZ
  /// camera its home pose turned and zoomed by ptz_at (same size, centre, near, distortion).
  /// Throws Error for an unknown id.
  Camera camera_at(std::string_view id, int frame);

  // Exact checkpoints (docs/checkpoints.md). A checkpoint holds the people's state at the last
  // frame people_at produced: a World of the same scene that restores it and is then asked for
  // a later frame produces it byte for byte as the World that saved it does, whatever either's
  // thread count. File: "SYNMOVCK", u32 format version, the scene key (checkpoint_key), i64
  // frame, u64 payload size, payload, sha256 (64 hex characters) of everything before it.

  /// Checkpoint format version this build writes and reads.
  static constexpr std::uint32_t kCheckpointVersion = 2;
  /// sha256 (hex) of what the people depend on: the scene's content except cameras, name and
  /// source (seed, fps, plan, exhibits, lights, groups, placements), WorldOptions::people and
  /// whether this build simulates visitor groups. A checkpoint of another key is refused.
  std::string checkpoint_key() const;
  /// The frame the people state describes (the last frame people_at produced), -1 before any.
  int people_frame() const;
  /// The checkpoint's bytes. Throws Error when there is no state to save (people_at never
  /// called, or WorldOptions::people is false).
  std::string checkpoint() const;
  /// checkpoint() written to `file` atomically (a temporary, then a rename).
  void save_checkpoint(const std::filesystem::path& file) const;
  /// Continues from a checkpoint: returns its frame, which people_at then gives without a step.
  /// `name` names the bytes in messages. Throws Error "checkpoint '<name>': <what is wrong>"
  /// when the bytes are not a checkpoint (magic), of another format version, truncated or with
  /// bytes after the end, damaged (checksum), of another scene or people options (key), or
  /// malformed; the World is then as it was before the call.
  int restore_checkpoint(std::string_view bytes, const std::string& name);
  /// restore_checkpoint of the file's bytes (Error naming the file when it cannot be read).
  int restore_checkpoint(const std::filesystem::path& file);

 private:
  /// Renders a list made for raster_camera(camera) (every render of this World goes through
  /// here): as it is without distortion, else remapped through the lens (docs/lens.md).
  FrameBuffers render_list(Renderer& renderer, const DrawList& list, const Camera& camera,
                           const RenderOptions& options) const;
  /// The camera lists are built for: `camera` itself without distortion, else the intermediate
  /// pinhole camera that holds every ray of its image. Throws Error for an impossible lens.
  Camera raster_camera(const Camera& camera, int threads) const;
  struct People;
  /// A People at frame 0 (crowd made, placed people reset to their placements).
  std::unique_ptr<People> start_people() const;
  /// Applies the logged commands that take effect at people.frame (driven.cpp).
  void apply_commands(People& people) const;
  /// Before the crowd's step to people.frame: the driven visitors' pulls (driven.cpp).
  void drive_visitors(People& people) const;
  /// Moves placed person i's off-route state (driven, or walking back) by one frame.
  void advance_placed(People& people, std::size_t i, double dt) const;
  /// What placed person i's animator gets at `time` (the frame people.frame shows; its route
  /// pose, or its driven state while off the route).
  CharacterInput placed_input(const People& people, std::size_t i, double time) const;
  /// command's checks against people (the state at people_frame()); throws Error.
  void check_command(const People& people, const PersonCommand& command) const;
  /// Commands by the frame they take effect at (stable within a frame), in call order.
  std::vector<std::pair<int, PersonCommand>> commands_;
  struct Light;
  struct Lens;
  Scene scene_;
  WorldOptions options_;
  PlanLayout layout_;
  StaticGeometry statics_;  ///< unbaked statics (empty once light_ holds the baked ones)
  std::vector<std::vector<int>> mesh_rooms_;  ///< per static mesh (cells.h mesh_rooms)
  std::unique_ptr<Light> light_;              ///< lights people (null without a bake)
  std::unique_ptr<People> people_;
  std::unique_ptr<Lens> lens_;  ///< remap tables of distorted cameras (lens.h; has its mutex)
  struct Ptz;
  /// PTZ orders and the last poses computed (ptz.cpp); made at the first PTZ call. A shared_ptr
  /// so that world.cpp, which never sees Ptz, can destroy it.
  std::shared_ptr<Ptz> ptz_;
  std::unique_ptr<PlanRouter> router_;  ///< routes on the plan (null without placed people)
  /// Driven visitors' routes: nodes kVisitorCornerMargin from corners, where the crowd's wall
  /// avoidance lets a visitor pass (made with the first command; null before).
  std::unique_ptr<PlanRouter> visitor_router_;
  /// Makes router_ and visitor_router_ when they are not made yet (driven.cpp).
  void make_routers();
  std::vector<PersonTrack> tracks_;  ///< per placement: its motion for all time
};

}  // namespace synmov
