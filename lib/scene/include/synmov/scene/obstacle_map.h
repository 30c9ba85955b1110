// synmov scene: the floor plan's walls and pedestals as convex 2-D obstacles with a grid index,
// and the swept-disc clip that keeps a moving body out of them (moved down from crowd/ so that
// world/ can route placed and driven people on the same geometry without crowd/). Metres, world
// x-y plane.
#pragma once

#include <glm/glm.hpp>
#include <span>
#include <string>
#include <vector>

#include "synmov/scene/model.h"

namespace synmov {

/// A convex obstacle of the floor plan.
struct Obstacle {
  std::vector<glm::dvec2> polygon;  ///< convex, counter-clockwise, metres
  std::string name;                 ///< "wall r1 edge 2", "pedestal e3", for messages
};

/// Convex obstacles with a uniform grid index. Build once; queries are const and thread-safe.
class ObstacleMap {
 public:
  ObstacleMap() = default;
  /// Walls of the floor plan (boxes of wall_thickness centred on room edges, door openings cut,
  /// corners closed) and pedestal footprints. Throws Error on a degenerate plan.
  static ObstacleMap from_scene(const Scene& scene);
  /// Adds a wall box of `thickness` centred on segment a-b (extended by thickness/2 at both
  /// ends when `extend_ends`).
  void add_wall(glm::dvec2 a, glm::dvec2 b, double thickness, std::string name,
                bool extend_ends = true);
  /// Adds a convex polygon (any orientation; made counter-clockwise). Throws Error if not
  /// convex or not finite.
  void add_polygon(std::vector<glm::dvec2> polygon, std::string name);
  /// Builds the grid index; call after the last add (the constructor helpers call it).
  void finalize(double cell_size = 1.0);

  std::span<const Obstacle> obstacles() const { return obstacles_; }
  /// Distance from p to the nearest obstacle (0 inside), m; +inf without obstacles in `range`.
  double clearance(glm::dvec2 p, double range, int* which = nullptr) const;
  /// Distance from segment a-b to the nearest obstacle, m (+inf beyond `range` of the segment).
  double segment_clearance(glm::dvec2 a, glm::dvec2 b, double range) const;
  /// Whether any obstacle lies within `range` of p (broad phase: by bounding boxes).
  bool any_near(glm::dvec2 p, double range) const;

  struct Clip {
    glm::dvec2 position;     ///< where the move ends
    glm::dvec2 normal{0.0};  ///< unit contact normal (out of the obstacle), zero without contact
    /// A second unit normal when the end touches two obstacles facing different ways (a
    /// corner), else zero: the velocity must lose its part into both.
    glm::dvec2 normal2{0.0};
    bool contact = false;  ///< the move was clipped
  };
  /// The swept guarantee: moves a disc of radius r from p0 towards p1 without its centre ever
  /// coming closer than min(r + epsilon, clearance(p0)) to any obstacle along the way; when
  /// the straight move would, it stops at the last safe point and slides along the contact
  /// tangent for the rest (again checked).
  Clip clip_move(glm::dvec2 p0, glm::dvec2 p1, double r, double epsilon) const;

  /// Whether the straight segment a-b keeps the same clearance clip_move guarantees from a:
  /// min(r + epsilon, clearance(a)) (used to keep a whole step's chord clear over substeps).
  bool chord_clear(glm::dvec2 a, glm::dvec2 b, double r, double epsilon) const;

  /// Candidate obstacle indices whose boxes meet [lo, hi] (sorted, unique) into `out`.
  void query(glm::dvec2 lo, glm::dvec2 hi, std::vector<int>& out) const;

 private:
  std::vector<Obstacle> obstacles_;
  std::vector<glm::dvec2> box_lo_, box_hi_;
  glm::dvec2 grid_lo_{0.0};
  double cell_ = 1.0;
  int nx_ = 0, ny_ = 0;
  std::vector<int> cell_start_, cell_items_;
};

}  // namespace synmov
