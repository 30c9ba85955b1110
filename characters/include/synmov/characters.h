// synmov characters: three-part key-frame people (legs, torso, head joined at the hip and neck
// joints, as Quake III models are), animation classes chosen from velocity, smooth transitions
// through a temporary key frame (paper Figure 6), client-controlled joint rotations with limits
// and a look-at helper (Figures 4 and 5), a procedural built-in person, and MD3 input/output.
//
// Frames and units (see docs/characters.md):
//  - World: right-handed, z up, metres (lib.h).
//  - Person frame: x forward, y left, z up, origin on the floor between the feet; the person
//    frame is the world frame rotated by `heading` about +z and moved to `position`.
//  - Part frames: the legs part is in the legs frame (the person frame turned by the legs yaw,
//    see Animator); the torso part is in the frame of the tag "tag_torso" of the legs; the head
//    part is in the frame of the tag "tag_head" of the torso.
//  - Joint rotations: unit quaternions in the parent tag frame. Euler decomposition used for
//    limits: q = Rz(yaw) * Ry(pitch) * Rx(roll); yaw > 0 turns left, pitch > 0 bends forward
//    (nose down), roll > 0 tilts towards the right shoulder. Radians.
//
// Everything here is deterministic: no clock, random numbers only from synmov::RandomStream.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "synmov/lib.h"

namespace synmov {

// ---------------------------------------------------------------------------------------------
// Quaternions

/// Spherical linear interpolation along the shortest arc between two unit quaternions; t in
/// [0, 1]. Computed in double with synmov::det (one input flipped when the dot product is
/// negative, a linear blend for tiny angles) and renormalised, so the result is unit length
/// to float precision for antipodal, identical and nearly identical inputs. q and -q give q.
glm::quat slerp_shortest(const glm::quat& a, const glm::quat& b, float t);

/// Angle of the rotation that takes a to b, radians in [0, pi] (q and -q are the same rotation).
double rotation_angle_between(const glm::quat& a, const glm::quat& b);

/// Rz(yaw) * Ry(pitch) * Rx(roll), radians.
glm::quat quat_from_ypr(double yaw, double pitch, double roll);

/// Inverse of quat_from_ypr: yaw, roll in (-pi, pi], pitch in [-pi/2, pi/2].
glm::dvec3 ypr_from_quat(const glm::quat& q);

// ---------------------------------------------------------------------------------------------
// Mesh checks: check_mesh and MeshCheckReport (closed, 2-manifold, oriented, the analysis
// shadow casters need) are in synmov/render/mesh_check.h, included through synmov/lib.h.

// ---------------------------------------------------------------------------------------------
// Character model

/// Cyclic actions (animation classes).
enum class AnimClass : std::uint8_t { Idle, Walk, Run, StrideLeft, StrideRight, WalkBack };
inline constexpr int kAnimClassCount = 6;
std::string_view anim_class_name(AnimClass c);

/// A key-frame animated triangle mesh with one material. Vertex v of frame f is at
/// positions[f * vertex_count + v] (part frame, metres); normals likewise (unit).
/// Triangles are counter-clockwise seen from outside.
struct Surface {
  std::string name;
  int material = 0;  ///< index into CharacterModel::materials
  std::size_t vertex_count = 0;
  std::vector<std::uint32_t> indices;
  std::vector<glm::vec2> uvs;  ///< vertex_count entries or empty
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
};

/// An attachment frame of a part, per frame: p_parent = origin + rotation * p_child.
struct TagFrame {
  glm::vec3 origin{0.0f};          ///< part frame, metres
  glm::quat rotation{1, 0, 0, 0};  ///< unit
};

/// One of the three parts.
struct Part {
  std::string name;
  int frame_count = 1;
  std::vector<Surface> surfaces;
  std::vector<std::string> tag_names;
  std::vector<TagFrame> tags;  ///< tags[f * tag_names.size() + t]
  /// Index of a tag by name, or -1.
  int find_tag(std::string_view name) const;
};

/// A run of key frames of one part forming a cycle.
struct FrameRange {
  int first = 0;  ///< first frame of the part
  int count = 1;  ///< frames in the cycle, >= 1; the last blends back into the first
  /// Seconds per cycle when the range runs on its own clock; 0 = follows the legs phase.
  double period = 0.0;
};

/// How one animation class is played.
struct ClassAnimation {
  FrameRange legs, torso;
  /// Metres travelled per full cycle (two steps) for moving classes; the phase advances by
  /// distance / cycle_distance so the stance foot stays put. Ignored (0) for Idle.
  double cycle_distance = 0.0;
  /// Seconds per cycle of the idle class.
  double idle_period = 4.0;
  /// Direction of travel the legs frames were made for, radians in the legs frame (0 forward,
  /// pi/2 left, -pi/2 right, pi backwards).
  double motion_yaw = 0.0;
};

/// A foot of the legs part, for the foot-sliding metric: its vertices in one surface.
struct FootMarker {
  int surface = 0;
  std::uint32_t first_vertex = 0, vertex_count = 0;
};

struct CharacterModel {
  std::string name;
  Part legs, torso, head;
  int tag_torso = 0;  ///< index of "tag_torso" in legs.tag_names
  int tag_head = 0;   ///< index of "tag_head" in torso.tag_names
  std::array<ClassAnimation, kAnimClassCount> classes{};
  std::vector<Material> materials;
  std::vector<FootMarker> feet;  ///< may be empty (MD3 models)
  double height = 1.75;          ///< metres, standing
};

/// Checks the model's internal consistency (frame ranges within frame counts, sizes of vertex
/// and tag arrays, finite data, tags present). Throws SceneError naming `model.name`.
void validate_model(const CharacterModel& model);

// ---------------------------------------------------------------------------------------------
// Built-in procedural person

/// Per-person parameters, drawn from RandomStream(seed, person_id, StreamPurpose::PersonParams).
struct PersonParams {
  double height = 1.75;  ///< metres, [1.50, 1.95]
  double build = 1.0;    ///< width factor, [0.85, 1.20]
  glm::vec3 skin{0.6f, 0.45f, 0.35f}, hair{0.1f}, shirt{0.3f, 0.3f, 0.6f}, trousers{0.15f},
      shoes{0.05f};          ///< linear albedo in [0, 1]
  double hair_volume = 1.0;  ///< [0.9, 1.15], hair ellipsoid scale
  /// Scales the segments around every primitive (not drawn at random): 1 gives about 2 200
  /// triangles, 0.5 about 700, 2 about 8 000. [0.25, 4].
  double mesh_detail = 1.0;
};

PersonParams draw_person_params(std::uint64_t seed, std::uint64_t person_id);

/// Key frames per cycle of each class of the procedural person.
inline constexpr int kProceduralFramesPerCycle = 8;

/// Builds the procedural person: closed, outward-oriented meshes (every surface a closed
/// 2-manifold on its own, so every part is closed), about 2 200 triangles at mesh_detail 1,
/// five materials (skin, hair, shirt, trousers, shoes), kProceduralFramesPerCycle key frames
/// per class. Throws Error on parameters outside the documented ranges (with some margin).
CharacterModel build_procedural_person(const PersonParams& params);

// ---------------------------------------------------------------------------------------------
// Animation state

/// Speed thresholds (m/s, person-frame ground speed) and direction sectors, with hysteresis.
struct ClassSelectionConfig {
  double idle_to_walk = 0.20;  ///< leave Idle above this
  double walk_to_idle = 0.10;  ///< enter Idle below this
  double walk_to_run = 2.10;   ///< enter Run above this (moving forward only)
  double run_to_walk = 1.90;   ///< leave Run below this
  /// Half width of the forward and backward sectors, radians (the side sectors are the rest).
  double sector_half_width = 0.785398163397448;  // pi / 4
  /// A person stays in its sector until the direction leaves it by this margin, radians.
  double sector_hysteresis = 0.174532925199433;  // 10 degrees
};

/// Joint rotation limits, radians, on the Euler decomposition (see the top of this file).
struct JointLimits {
  double yaw_min, yaw_max, pitch_min, pitch_max, roll_min, roll_max;
  /// Clamps each Euler angle of q into its range.
  glm::quat clamp(const glm::quat& q) const;
  /// Whether q is within the limits to `tolerance` radians.
  bool contains(const glm::quat& q, double tolerance = 1e-4) const;
};

/// Default limits: torso at the hip joint yaw +-50 deg, pitch -15..+30, roll +-15; head at the
/// neck yaw +-70, pitch -40..+50, roll +-20.
JointLimits default_torso_limits();
JointLimits default_head_limits();

struct AnimatorConfig {
  ClassSelectionConfig selection{};
  JointLimits torso_limits = default_torso_limits();
  JointLimits head_limits = default_head_limits();
  double transition_time = 0.25;        ///< seconds from the temporary key frame to the new class
  double max_torso_rate = 2.0943951;    ///< rad/s the torso joint turns at most (120 deg/s)
  double max_head_rate = 4.1887902;     ///< rad/s the head joint turns at most (240 deg/s)
  double max_legs_yaw_rate = 6.981317;  ///< rad/s the legs turn at most towards travel (400 deg/s)
  bool align_legs_to_velocity = true;   ///< turn the legs to the travel direction within a sector
  /// Choose the new class's starting phase that best matches the temporary key frame.
  bool match_phase_on_transition = true;
};

/// Joint rotations (unit quaternions, parent tag frame) for torso (hip joint) and head (neck).
struct JointRotations {
  glm::quat torso{1, 0, 0, 0};
  glm::quat head{1, 0, 0, 0};
};

/// What a client tells the renderer about a person each frame.
struct CharacterInput {
  glm::dvec3 position{0.0};  ///< world, metres; the person-frame origin
  glm::dvec2 velocity{0.0};  ///< world ground velocity, m/s
  double heading = 0.0;      ///< radians about +z, 0 = facing +x
  /// Target joint rotations; clamped to the limits and approached at the max rates. Absent:
  /// the joints relax to identity.
  std::optional<JointRotations> joints;
};

/// Local (part-frame) pose of the three parts: vertices of every surface and every tag.
struct LocalPose {
  std::array<std::vector<std::vector<glm::vec3>>, 3> positions;  ///< [part][surface][vertex]
  std::array<std::vector<std::vector<glm::vec3>>, 3> normals;
  std::array<std::vector<TagFrame>, 3> tags;  ///< [part][tag]
};

/// Everything the animator keeps per person between frames.
struct CharacterState {
  AnimClass anim = AnimClass::Idle;
  double phase = 0.0;        ///< legs cycle phase in [0, 1); Idle advances it by dt / idle_period
  double torso_clock = 0.0;  ///< seconds, for ranges with their own period
  double legs_yaw = 0.0;     ///< radians, legs frame relative to the person frame
  double distance = 0.0;     ///< metres walked since reset (|v| dt summed)
  glm::dvec3 position{0.0};
  double heading = 0.0;
  glm::dvec2 velocity{0.0};
  JointRotations joints;  ///< current (clamped, rate-limited)
  bool in_transition = false;
  double transition_elapsed = 0.0;  ///< seconds since the class change
  LocalPose transition_from;        ///< the temporary key frame (valid while in_transition)
};

/// Class the selection rules give for a person-frame velocity, given the current class
/// (hysteresis). Exposed for tests and documentation tables.
AnimClass select_class(glm::dvec2 person_velocity, AnimClass current,
                       const ClassSelectionConfig& config = {});

/// Steps one person. Deterministic: the state depends only on the inputs and dt values.
class Animator {
 public:
  explicit Animator(const CharacterModel& model, AnimatorConfig config = {});
  /// Starts at `input` with no transition, phase 0, joints at their (clamped) targets.
  void reset(const CharacterInput& input);
  /// Advances by dt seconds (> 0, finite) to the new input. Throws Error on non-finite input.
  void step(const CharacterInput& input, double dt);
  /// Continues from `state` (a checkpoint's, read_character_state): later steps are bit for bit
  /// those of the animator that state was saved from. Throws Error when the state does not fit
  /// this animator's model (class out of range, non-finite values, a transition pose of other
  /// sizes than the model's).
  void restore(const CharacterState& state);
  const CharacterState& state() const { return state_; }
  const CharacterModel& model() const { return *model_; }
  const AnimatorConfig& config() const { return config_; }

 private:
  const CharacterModel* model_;
  AnimatorConfig config_;
  CharacterState state_;
};

/// Checkpoints (docs/checkpoints.md): every field of `state`, bit for bit (binary_io.h).
void write_character_state(BinaryWriter& out, const CharacterState& state);
/// Reads what write_character_state wrote; throws Error (BinaryReader's message) when truncated
/// or malformed. Whether it fits a model is Animator::restore's check.
CharacterState read_character_state(BinaryReader& in);

/// Part-frame pose for a state (key frames interpolated, blended from the temporary key frame
/// during a transition).
LocalPose evaluate_local_pose(const CharacterModel& model, const CharacterState& state,
                              const AnimatorConfig& config = {});

// ---------------------------------------------------------------------------------------------
// Look-at (Figure 5)

/// Joint rotations that turn the eyes towards a world point: the head turns first within its
/// limits, the torso takes the rest within its limits (yaw and pitch each). A target straight
/// behind is turned towards on the side of `previous` (left when previous has no yaw), so the
/// choice does not flip between frames. eye_height is metres above the person origin.
JointRotations look_at(const glm::dvec3& position, double heading, const glm::dvec3& target,
                       double eye_height, const JointLimits& torso_limits,
                       const JointLimits& head_limits, const JointRotations* previous = nullptr);

/// Joint rotations from angles relative to the body heading (a character client's targets,
/// issue 17): the torso turned by torso_yaw, the head (which sits on the torso) turned so that
/// it faces head_yaw from the body and pitched by head_pitch (positive looks down, like
/// look_at). Radians; the Animator clamps them to the limits and turns at the max rates.
JointRotations joints_from_body_angles(double torso_yaw, double head_yaw, double head_pitch);

// ---------------------------------------------------------------------------------------------
// Posing

/// World-space meshes of one person: one Mesh per surface, material indexing `materials`,
/// instance_id = person id, object_id 0.
struct PersonPose {
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::size_t triangle_count() const;
};

/// Poses a person: vertices computed once on the CPU for both backends.
PersonPose pose_person(const CharacterModel& model, const CharacterState& state,
                       std::uint16_t person_id, const AnimatorConfig& config = {});

/// Appends a pose to the dynamic lists for make_draw_list, offsetting material indices by
/// dynamic_materials.size().
void append_pose(const PersonPose& pose, std::vector<Mesh>& dynamic,
                 std::vector<Material>& dynamic_materials);
/// Same, moving the meshes out of a pose that is not needed any more.
void append_pose(PersonPose&& pose, std::vector<Mesh>& dynamic,
                 std::vector<Material>& dynamic_materials);

// ---------------------------------------------------------------------------------------------
// Motion quality metrics

/// Foot sliding: for each consecutive pair of poses and each foot that touches the floor (its
/// lowest vertex below contact_height) in both, the ground-plane displacement of the vertex
/// that is lowest in the first pose. slide_per_metre = total / distance walked.
class FootSlideMeter {
 public:
  explicit FootSlideMeter(double contact_height = 0.01) : contact_height_(contact_height) {}
  /// Adds a pose of `model` (legs meshes are pose.meshes[0 .. legs surfaces)) and the distance
  /// walked since the previous pose, metres.
  void add(const CharacterModel& model, const PersonPose& pose, double distance);
  double total_slide() const { return slide_; }  ///< metres
  double distance() const { return distance_; }  ///< metres
  double slide_per_metre() const { return distance_ > 0 ? slide_ / distance_ : 0.0; }
  double max_step_slide() const { return max_step_; }  ///< metres, worst single frame

 private:
  double contact_height_;
  double slide_ = 0, distance_ = 0, max_step_ = 0;
  std::vector<std::vector<glm::vec3>> previous_;  // per foot: its vertices
  bool have_previous_ = false;
};

/// Largest distance any vertex moves between two poses of the same model, metres.
double max_vertex_jump(const PersonPose& a, const PersonPose& b);

// ---------------------------------------------------------------------------------------------
// MD3 (Quake III) models

/// One MD3 file in memory, in file units (Quake units) and file winding (clockwise seen from
/// outside, as Quake III draws).
struct Md3Surface {
  std::string name;
  std::vector<std::string> shaders;
  int frame_count = 0;
  int vertex_count = 0;
  std::vector<std::array<std::int32_t, 3>> triangles;
  std::vector<glm::vec2> st;
  std::vector<glm::vec3> positions;  ///< [frame * vertex_count + v], decoded (int16 / 64)
  std::vector<glm::vec3> normals;    ///< decoded lat/lng, unit
};
struct Md3Frame {
  glm::vec3 min_bounds{0.0f}, max_bounds{0.0f}, local_origin{0.0f};
  float radius = 0.0f;
  std::string name;
};
struct Md3Tag {
  std::string name;
  glm::vec3 origin{0.0f};
  glm::mat3 axes{1.0f};  ///< columns = the tag's x, y, z axes in the model frame
};
struct Md3Model {
  std::string name;
  std::vector<Md3Frame> frames;
  std::vector<std::string> tag_names;
  std::vector<Md3Tag> tags;  ///< [frame * tag_names.size() + t]
  std::vector<Md3Surface> surfaces;
};

/// Limits enforced by the parser (those of Quake III).
inline constexpr int kMd3MaxFrames = 1024, kMd3MaxTags = 16, kMd3MaxSurfaces = 32,
                     kMd3MaxShaders = 256, kMd3MaxVertices = 4096, kMd3MaxTriangles = 8192;

/// Parses an MD3 file from memory. Validates magic "IDP3", version 15, every count against the
/// limits above, every offset and size against the buffer, surface magic and frame counts,
/// NUL-terminated names, finite frames and tags, triangle indices below the vertex count.
/// Throws SceneError(name, "<field path>", reason); never reads outside `bytes`.
Md3Model parse_md3(std::span<const std::uint8_t> bytes, std::string_view name);
/// Reads and parses a file. Throws SceneError (also when it cannot be read).
Md3Model load_md3(const std::filesystem::path& path);
/// Serialises a model (positions rounded to 1/64 unit, must fit int16 after scaling). Throws
/// Error when a value does not fit the format.
std::vector<std::uint8_t> write_md3(const Md3Model& model);

/// One line of animation.cfg: first frame, frame count, looping frames, frames per second.
struct Md3Animation {
  int first = 0, count = 0, looping = 0;
  double fps = 0;
};
/// The 25 Quake III player animations in file order (BOTH_DEATH1 ... LEGS_TURN).
inline constexpr int kMd3AnimationCount = 25;
std::string_view md3_animation_name(int index);
struct Md3AnimationConfig {
  std::array<Md3Animation, kMd3AnimationCount> animations{};
  glm::vec3 head_offset{0.0f};
  std::string sex, footsteps;
};
/// Parses animation.cfg. Throws SceneError(name, "line N", reason) on a malformed line, a
/// missing animation, or counts that are negative or too large.
Md3AnimationConfig parse_animation_cfg(std::string_view text, std::string_view name);
/// Writes animation.cfg text that parse_animation_cfg reads back.
std::string write_animation_cfg(const Md3AnimationConfig& cfg);

struct Md3ImportOptions {
  double metres_per_unit = 0.0254;  ///< Quake units taken as inches
  /// Nominal speed of each Quake III legs animation (units per second) used to set the cycle
  /// distance: walk and back 160, run 320 (the game's default speeds).
  double walk_speed_units = 160.0, run_speed_units = 320.0, back_speed_units = 160.0;
};

/// What an import found about the meshes (shadow casters need closed meshes).
struct Md3ImportReport {
  std::vector<std::string> lines;  ///< one per surface: name, triangles, closed or not
  bool all_closed = false;
};

/// Builds a CharacterModel from lower/upper/head MD3 files and animation.cfg. Class mapping:
/// Idle = LEGS_IDLE, Walk = LEGS_WALK, Run = LEGS_RUN, WalkBack = LEGS_BACK, StrideLeft and
/// StrideRight = LEGS_WALK with the legs turned +-90 deg; torso = TORSO_STAND for all. Units
/// converted to metres; the legs moved so the lowest idle vertex is on the floor. Throws
/// SceneError naming the file that is wrong (missing tag_torso in lower, tag_head in upper...).
CharacterModel import_md3_character(const Md3Model& lower, const Md3Model& upper,
                                    const Md3Model& head, const Md3AnimationConfig& cfg,
                                    const Md3ImportOptions& options = {},
                                    Md3ImportReport* report = nullptr);
/// Loads lower.md3, upper.md3, head.md3 and animation.cfg from a folder.
CharacterModel load_md3_character(const std::filesystem::path& folder,
                                  const Md3ImportOptions& options = {},
                                  Md3ImportReport* report = nullptr);

/// Exports one part of a character (all its frames) as an MD3 model in Quake units
/// (metres / metres_per_unit), e.g. the procedural person for other tools.
Md3Model export_md3_part(const CharacterModel& model, int part, double metres_per_unit = 0.0254);
/// Writes lower.md3, upper.md3, head.md3 and animation.cfg into `folder` (created if needed):
/// Idle, Walk, Run and WalkBack become LEGS_IDLE, LEGS_WALK, LEGS_RUN and LEGS_BACK (Quake III
/// has no sideways animations; on import the strides use LEGS_WALK with turned legs), the idle
/// torso becomes TORSO_STAND, fps set so import_md3_character recovers the cycle distances.
/// The legs are moved down by the tag_torso height of the first frame (Quake III puts the
/// lower model's origin at the hips). Throws Error when a value does not fit the format.
void write_md3_character(const CharacterModel& model, const std::filesystem::path& folder,
                         const Md3ImportOptions& options = {});

}  // namespace synmov
