// synmov fields: occlusion-aware distance fields of exhibits and doors, interest fields, and the
// group leaders that tour the museum by following them (paper, Section 3, "dominant interest
// field"; docs/fields.md).
//
// Frames and units: world x, y on the floor (z up), metres; times in seconds. A FloorGrid covers
// the rooms' bounding box with square cells; cell (i, j) has its centre at
// origin + ((i + 0.5) h, (j + 0.5) h), i along +x, j along +y, linear index j * nx + i.
//
// Pipeline: FloorGrid (free cells of the floor plan) -> FieldSource (an exhibit or a door as a
// convex polygon) -> DistanceField D_i (one of four methods) -> MuseumFields (all exhibits and
// doors of a scene) -> Leader / simulate_leader (a group's tour under its strategy).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "synmov/lib.h"

namespace synmov::fields {

/// A polygon, counter-clockwise seen from +z, metres.
using Polygon = std::vector<glm::dvec2>;

// ---------------------------------------------------------------------------------------------
// Floor grid

struct GridOptions {
  double cell_size = 0.1;     ///< h, metres, finite and > 0
  double agent_radius = 0.0;  ///< metres, >= 0: every obstacle box grows by it on every side
  std::int64_t max_cells = std::int64_t(1) << 24;  ///< cap on nx * ny (Error beyond it)
};

enum class ObstacleKind { Wall, Pedestal };

/// A convex obstacle (box). `shape` is the geometric box grown by the agent radius; `raster` is
/// what the grid marks (walls are thickened to at least one cell so that they stay 4-connected
/// and no ray or path leaks through them at coarse cell sizes).
struct Obstacle {
  ObstacleKind kind = ObstacleKind::Wall;
  Polygon shape;      ///< 4 vertices, CCW, metres
  Polygon raster;     ///< 4 vertices, CCW, metres, contains `shape`
  std::string owner;  ///< room id (walls) or exhibit id (pedestals)
};

/// A door opening as the grid sees it.
struct DoorGap {
  std::string id;
  glm::dvec2 centre{0.0};   ///< on the wall line, metres
  glm::dvec2 along{1, 0};   ///< unit, along the wall
  glm::dvec2 inward{0, 1};  ///< unit normal pointing into `room`
  std::string room;         ///< first room (in plan order) whose edge holds the door
  double half_width = 0;    ///< metres, width / 2 - agent radius (> 0)
  double half_depth = 0;    ///< metres, wall_thickness / 2 + agent radius
  bool exterior = false;    ///< true when only one room has the door on its outline
};

/// A convex corner of the free space (a vertex of an obstacle where the blocked directions form
/// one arc of less than 180 degrees). Shortest paths bend only at such corners.
struct Corner {
  glm::dvec2 at{0.0};         ///< metres
  double blocked_from = 0.0;  ///< radians: the blocked arc runs counter-clockwise from here
  double blocked_to = 0.0;    ///< radians, blocked_from < blocked_to < blocked_from + pi
};

/// Occupancy of the floor: a cell is free when its centre lies inside some room and inside no
/// obstacle raster box (door gaps are simply where the walls are not). Deterministic: the same
/// plan and options give the same cells on every machine.
class FloorGrid {
 public:
  /// Builds the grid of `plan` with the pedestals of `exhibits` as obstacles. `source_name` names
  /// the scene in error messages. Throws Error for a bad cell size or agent radius or too many
  /// cells, and SceneError (json paths /plan/..., /exhibits/k) for a room with < 3 vertices, a
  /// door on no room edge or narrower than the agent, an exhibit outside its room, a pedestal
  /// overlapping a wall, a painting not on a wall of its room.
  FloorGrid(const FloorPlan& plan, std::span<const Exhibit> exhibits, const GridOptions& options,
            std::string source_name = "<floor plan>");
  /// Cell size chosen so that the longer side of the rooms' bounding box spans `cells` cells.
  static double cell_size_for(const FloorPlan& plan, int cells);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double cell_size() const { return h_; }
  double agent_radius() const { return radius_; }
  glm::dvec2 origin() const { return origin_; }  ///< lower-left corner of cell (0, 0)
  std::int64_t cell_count() const { return std::int64_t(nx_) * ny_; }
  int index(int i, int j) const { return j * nx_ + i; }
  bool in_bounds(int i, int j) const { return i >= 0 && j >= 0 && i < nx_ && j < ny_; }
  bool is_free(int i, int j) const { return in_bounds(i, j) && free_[index(i, j)] != 0; }
  bool is_free_index(int k) const { return free_[k] != 0; }
  glm::dvec2 cell_centre(int i, int j) const {
    return origin_ + glm::dvec2((i + 0.5) * h_, (j + 0.5) * h_);
  }
  /// The cell containing p, or nullopt outside the grid.
  std::optional<glm::ivec2> cell_at(glm::dvec2 p) const;
  /// True when p lies in a free cell.
  bool is_free_point(glm::dvec2 p) const;
  /// Geometric test (no grid): p inside some room polygon.
  bool inside_rooms(glm::dvec2 p) const;
  /// Geometric test (no grid): p outside every room or inside an obstacle `shape`.
  bool blocked_point(glm::dvec2 p) const;
  /// Grid line of sight from a to b: every cell the segment crosses is free, except cells
  /// that lie within `allowance` metres of either end (ends that sit on an obstacle corner or a
  /// source edge, inside the rasterized obstacle). Cells outside the grid block.
  bool grid_clear(glm::dvec2 a, glm::dvec2 b, double allowance) const {
    return grid_clear(a, b, allowance, allowance);
  }
  /// The same with separate allowances at a and at b (metres).
  bool grid_clear(glm::dvec2 a, glm::dvec2 b, double allowance_a, double allowance_b) const;

  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  const std::vector<DoorGap>& doors() const { return doors_; }
  const std::vector<Corner>& corners() const { return corners_; }
  const FloorPlan& plan() const { return plan_; }
  const std::vector<Exhibit>& exhibits() const { return exhibits_; }
  const std::string& source_name() const { return source_name_; }
  /// 1 = free, 0 = not, per linear index.
  const std::vector<std::uint8_t>& free_mask() const { return free_; }
  /// 1 where an obstacle raster covers the cell centre (for pictures), per linear index.
  const std::vector<std::uint8_t>& obstacle_mask() const { return obstacle_; }

 private:
  FloorPlan plan_;
  std::vector<Exhibit> exhibits_;
  std::string source_name_;
  double h_ = 0, radius_ = 0;
  int nx_ = 0, ny_ = 0;
  glm::dvec2 origin_{0.0};
  std::vector<std::uint8_t> free_, obstacle_;
  std::vector<Obstacle> obstacles_;
  std::vector<DoorGap> doors_;
  std::vector<Corner> corners_;
};

// ---------------------------------------------------------------------------------------------
// Sources and distance fields

/// What a field measures the distance to: a convex polygon, of which only some edges emit
/// interest rays (a painting emits only from its face; a door from its two faces).
/// D(x) = length of the shortest obstacle-free path from x to an emitting edge (0 inside).
struct FieldSource {
  std::string id;           ///< exhibit or door id
  Polygon shape;            ///< convex, CCW, metres
  std::vector<bool> emits;  ///< per edge k = shape[k] -> shape[k + 1]
  glm::dvec2 stand{0.0};    ///< a free cell centre next to the source (where a visitor stands)
  /// Distance from p to the emitting edges, counting only edges whose outer side p is on (0
  /// inside the polygon, +inf when no emitting edge faces p); `closest` gets the nearest point.
  double distance(glm::dvec2 p, glm::dvec2* closest = nullptr) const;
};

/// Source of exhibit `index` of grid.exhibits(): a pedestal's grown box (all edges emit) or the
/// part of the wall behind a painting (its face emits). Throws SceneError (/exhibits/k) when no
/// free cell touches it (an exhibit buried in a wall or obstacle).
FieldSource exhibit_source(const FloorGrid& grid, std::size_t index);
/// Source of door `index` of grid.doors(): the opening box through the wall, both faces emit.
FieldSource door_source(const FloorGrid& grid, std::size_t index);

enum class FieldMethod {
  InterestRays,          ///< the paper's interest rays with secondary emission at corners
  Dijkstra8,             ///< 8-neighbour Dijkstra on the cell centres
  FastMarching,          ///< Eikonal fast marching, order FieldOptions::fmm_order
  ExactVisibilityGraph,  ///< exact Euclidean shortest paths (slow: the accuracy reference)
};
/// "paper" | "dijkstra" | "fmm" | "exact". Throws Error for anything else.
FieldMethod parse_field_method(std::string_view name);
std::string_view field_method_name(FieldMethod method);

struct FieldOptions {
  FieldMethod method = FieldMethod::InterestRays;
  int fmm_order = 2;  ///< 1 or 2
  /// kappa in (0, 1]: lambda(x) = kappa^g(x), g = secondary emissions on the ray that reached x.
  double depression = 0.6;
};

/// Work done by a field computation (for benchmarks and docs).
struct FieldStats {
  int seeds = 0;               ///< cells next to the source given their exact distance
  int emitters = 0;            ///< secondary emitters that emitted (InterestRays)
  std::int64_t rays = 0;       ///< rays cast
  std::int64_t ray_cells = 0;  ///< cells visited by rays
  std::int64_t repaired = 0;   ///< cells lowered or filled by the 8-neighbour repair pass
  /// Cells raised so that every reached cell has a lower 8-neighbour it can step to (no corner
  /// cutting): basins where the geometric path cuts a blocked cell's corner (InterestRays, Exact).
  std::int64_t drained = 0;
};

/// A distance field D over a FloorGrid's free cells: metres, +inf where not reached (not free,
/// or not connected to the source). Also holds the generation g of each cell (0 = the source is
/// in direct sight, k = k secondary emissions) that gives the visibility factor lambda.
class DistanceField {
 public:
  /// Throws Error when options are out of range. The grid is shared, not copied.
  static DistanceField compute(std::shared_ptr<const FloorGrid> grid, const FieldSource& source,
                               const FieldOptions& options = {});

  const FloorGrid& grid() const { return *grid_; }
  const std::shared_ptr<const FloorGrid>& grid_ptr() const { return grid_; }
  const FieldSource& source() const { return source_; }
  FieldMethod method() const { return method_; }
  const FieldStats& stats() const { return stats_; }
  double depression() const { return kappa_; }

  float at(int i, int j) const { return values_[grid_->index(i, j)]; }
  const std::vector<float>& values() const { return values_; }
  /// Secondary emissions on the way to cell (i, j); 255 where not reached.
  int generation(int i, int j) const { return generation_[grid_->index(i, j)]; }
  /// lambda in (0, 1] of cell (i, j): kappa^g; for Dijkstra8 / FastMarching / Exact, g is 0 where
  /// the source is in direct sight and 1 elsewhere.
  double lambda(int i, int j) const;

  /// D at a world point: bilinear over the free cell centres around p (renormalised over those
  /// reached), the nearest cell's value when none is; +inf outside the grid or unreached.
  double distance_at(glm::dvec2 p) const;
  /// lambda of the cell containing p (piecewise constant: the paper's field discontinuities);
  /// 0 where not reached.
  double lambda_at(glm::dvec2 p) const;
  /// grad D at p (dimensionless, |grad D| ~ 1): central differences per cell (one-sided next to
  /// obstacles), interpolated bilinearly so a point follower does not zig-zag between cells.
  /// Zero where nothing around p is reached.
  glm::dvec2 gradient_at(glm::dvec2 p) const;

 private:
  std::shared_ptr<const FloorGrid> grid_;
  FieldSource source_;
  FieldMethod method_ = FieldMethod::InterestRays;
  double kappa_ = 0.6;
  std::vector<float> values_;
  std::vector<std::uint8_t> generation_;
  FieldStats stats_;
  friend struct FieldBuilder;
};

/// Moves p by `length` metres down the field (along -grad D, in steps of at most half a cell),
/// never into a non-free cell and never cutting a blocked cell's corner: it slides along
/// obstacles and, where the interpolated gradient fails, steps toward the lowest 8-neighbour
/// cell, or toward the first move of the shortest move sequence (within 3 cells) that reaches a
/// lower cell. Returns p unchanged at the minimum (the source).
glm::dvec2 descend(const DistanceField& field, glm::dvec2 p, double length);

/// Exact reference: Euclidean shortest paths in the polygonal free space (obstacle shapes, room
/// outlines, exterior door openings), by Dijkstra over the visibility graph of the grid's convex
/// corners. Cost O(V^2 O) to build and O(V O) per query (V corners, O obstacles).
class ExactReference {
 public:
  ExactReference(const FloorGrid& grid, const FieldSource& source);
  /// Shortest path length from p to the source, metres; +inf when p is blocked or unreachable.
  double distance(glm::dvec2 p) const;
  std::size_t vertex_count() const { return vertices_.size(); }

 private:
  bool clear(glm::dvec2 a, glm::dvec2 b) const;
  double direct(glm::dvec2 p) const;
  const FloorGrid* grid_;
  FieldSource source_;
  std::vector<glm::dvec2> vertices_;
  std::vector<double> dist_;
  std::vector<std::array<glm::dvec2, 2>> door_segments_;  ///< exterior openings (block)
  std::vector<std::array<double, 4>> boxes_;              ///< obstacle bounding boxes
};

// ---------------------------------------------------------------------------------------------
// Interest and leaders

struct InterestParams {
  double fruition_rate = 0.05;    ///< nu, interest per second spent at the exhibit (eta in [0, 1])
  double sigma = 1.5;             ///< metres: distance scale at which an exhibit is enjoyed
  double stop_distance = 1.0;     ///< metres: the leader stands when D of its target <= this
  double done_threshold = 0.02;   ///< an exhibit with eta <= this is done
  double exit_distance = 0.6;     ///< metres: the leader has left when D of the exit <= this
  double rate_jitter = 0.1;       ///< fruition rate of each exhibit varies by +-this (relative),
                                  ///< seeded per (scene seed, group)
  double default_interest = 0.5;  ///< eta(0) of every exhibit for a group with no tastes
  int exact_plan_limit = 12;      ///< Planned: exact DP up to this many exhibits (<= 16)
  /// Casual / TimeLimited: the leader keeps its current exhibit until another one's E_I exceeds
  /// it by this factor (relative, >= 0). 0 is the paper's pure argmax, which chatters where a
  /// lambda jump makes two exhibits trade places step after step.
  double switch_margin = 0.15;
};

/// The group's profile eta_i(0) for each exhibit: the largest taste weight among the exhibit's
/// labels (0 when none matches), clamped to [0, 1]; default_interest for every exhibit when the
/// group has no tastes at all.
std::vector<double> initial_interest(const Scene& scene, const VisitorGroup& group,
                                     const InterestParams& params = {});

/// Every exhibit's and door's field over one grid of a scene.
/// Called after each field a MuseumFields computes: (fields done, fields in all). It may throw to
/// abandon the work (the exception leaves the constructor); used for progress and Ctrl-C.
using FieldProgress = std::function<void(std::size_t done, std::size_t total)>;

class MuseumFields {
 public:
  /// Throws like FloorGrid, and SceneError (/exhibits/k) when an exhibit cannot be reached from
  /// the first door (or, with no doors, from exhibit 0): a room with no door. `progress`, when
  /// set, is called after each exhibit and door field.
  MuseumFields(const Scene& scene, const GridOptions& grid_options = {},
               const FieldOptions& field_options = {}, const FieldProgress& progress = {});

  const FloorGrid& grid() const { return *grid_; }
  const std::shared_ptr<const FloorGrid>& grid_ptr() const { return grid_; }
  std::size_t exhibit_count() const { return exhibit_fields_.size(); }
  const DistanceField& exhibit_field(std::size_t i) const { return exhibit_fields_[i]; }
  /// Index into grid().doors() of the door with this id, or -1.
  int find_door(std::string_view id) const;
  const DistanceField& door_field(std::size_t door_index) const { return door_fields_[door_index]; }

  /// E_I^i(p) = eta / (1 + D_i(p)) * lambda_i(p); 0 where unreached.
  double interest(std::size_t i, double eta, glm::dvec2 p) const;
  /// grad_x E_I^i at p with lambda held piecewise constant (its jumps select the dominant
  /// exhibit, they do not push): -eta lambda grad D / (1 + D)^2.
  glm::dvec2 interest_gradient(std::size_t i, double eta, glm::dvec2 p) const;
  /// argmax_i E_I^i(p) over exhibits with eta_i > done_threshold; -1 when none (lowest index
  /// wins ties).
  int dominant(std::span<const double> eta, glm::dvec2 p, double done_threshold) const;

 private:
  std::shared_ptr<const FloorGrid> grid_;
  std::vector<DistanceField> exhibit_fields_, door_fields_;
};

/// Orienteering problem of the Planned strategy: nodes 0..n-1 are exhibits, node n is the start
/// and end (the entry door). travel[a][b] = seconds from a to b ((n+1) x (n+1)); dwell[i] =
/// seconds spent at i; a tour 0 -> i1 -> ... -> ik -> n must fit in `budget` seconds.
struct TourProblem {
  std::vector<double> score, dwell;
  std::vector<std::vector<double>> travel;
  double budget = 0;
};
struct TourPlan {
  std::vector<int> order;  ///< exhibits in visiting order
  double score = 0;        ///< sum of their scores
  double time = 0;         ///< seconds: walking, dwelling and walking back to the exit
  bool exact = false;      ///< true when found by the exact DP over subsets
};
/// Maximises the sum of scores within the budget: DP over subsets (exact) for n <= exact_limit
/// (<= 16), else greedy best-ratio insertion with 2-opt (heuristic). Ties: shorter time, then
/// lexicographically smaller order. Nodes with score <= 0 are never visited.
TourPlan plan_tour(const TourProblem& problem, int exact_limit = 12);

enum class LeaderMode { Visiting, Exiting, Left };

struct LeaderSample {
  double t = 0;              ///< scene time, seconds
  glm::dvec2 position{0.0};  ///< metres
  int dominant = -1;         ///< exhibit index, -1 while exiting / gone
  LeaderMode mode = LeaderMode::Visiting;
};

/// A group leader (paper: x_l(t + dt) = x_l + v_l dt grad E / |grad E|). Casual follows the
/// dominant interest; TimeLimited also heads for the exit (the entry door) once
/// elapsed + D_exit / v_l reaches the time budget; Planned visits plan_tour()'s order. All head
/// for the exit when their interests are spent.
class Leader {
 public:
  /// Starts at the entry door's stand point (or `start` when given; then the exit is the entry
  /// door if the group names one, else none and the leader just stops when done). Throws
  /// SceneError for an unknown entry door, or no door and no start.
  Leader(const MuseumFields& fields, const Scene& scene, const VisitorGroup& group,
         const InterestParams& params = {}, std::optional<glm::dvec2> start = std::nullopt);

  /// Advances by dt seconds (> 0): interest decay at the current position, then the move.
  void step(double dt);
  double time() const { return t_; }
  glm::dvec2 position() const { return x_; }
  int dominant() const { return dominant_; }
  LeaderMode mode() const { return mode_; }
  std::span<const double> interest() const { return eta_; }
  const TourPlan& plan() const { return plan_; }

  /// Checkpoints (docs/checkpoints.md): what steps change, bit for bit (interest left, time,
  /// position, dominant exhibit, mode, tour progress). The rest (fruition rates, the tour plan,
  /// the exit door) is what the constructor builds from the scene.
  void save_state(BinaryWriter& out) const;
  /// Continues from save_state of a leader of the same group of the same scene: later steps
  /// are bit for bit those of the saved leader. Throws Error (BinaryReader's message) when the
  /// bytes are truncated or do not fit this leader (exhibit count, mode, indices).
  void load_state(BinaryReader& in);

 private:
  void choose_target();
  const MuseumFields* fields_;
  VisitorGroup group_;
  InterestParams params_;
  std::vector<double> eta_, rate_;
  int exit_door_ = -1;
  double t_ = 0, t0_ = 0;
  glm::dvec2 x_{0.0};
  int dominant_ = -1;
  LeaderMode mode_ = LeaderMode::Visiting;
  TourPlan plan_;
  std::size_t plan_pos_ = 0;
};

/// Samples of a leader from group.entry_time to entry_time + duration every dt seconds (the first
/// sample at entry_time; the last when it has left). Throws Error for dt <= 0 or duration < 0.
std::vector<LeaderSample> simulate_leader(const MuseumFields& fields, const Scene& scene,
                                          const VisitorGroup& group, double duration, double dt,
                                          const InterestParams& params = {});

// ---------------------------------------------------------------------------------------------
// Pictures

/// Heat map of lambda / (1 + D) over the floor (darker = stronger attraction, as the paper's
/// Figure 10), walls dark brown, pedestals tan, outside grey, unreached free cells pink, the
/// source outlined in red. `max_side` = pixels along the longer side.
Image<std::uint8_t> render_field(const DistanceField& field, int max_side = 1024);
/// Top-down picture of a leader's tour: floor plan, exhibits in id_colour(i + 1), the path
/// coloured by the dominant exhibit of each step (black while exiting), start in green.
Image<std::uint8_t> render_tour(const MuseumFields& fields, std::span<const LeaderSample> tour,
                                int max_side = 1024);
/// CSV "t,x,y,dominant,mode" (dominant = exhibit id or empty), one line per sample.
std::string tour_csv(const FloorGrid& grid, std::span<const LeaderSample> tour);

}  // namespace synmov::fields
