// synmov scene: the floor-plan layout, computed once from a scene and read by everything that
// needs walls, doors or pedestal footprints (validation, static geometry, fields/, crowd/): the
// shared wall pieces, the door openings (which room edges each door cuts, the rooms it joins),
// the junction pillars and the pedestal footprints. Also the room-outline predicates and the
// ear-clipping triangulation. Metres in the world x-y plane (z up).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "synmov/scene/model.h"

namespace synmov {

/// The one tolerance of the floor plan, metres: a point this close to a room edge (distance to
/// the closed segment) lies on it. Doors and paintings must be within it of their wall, and a
/// vertex of one room within it of another room's edge splits that edge. 1 mm: far above the
/// rounding of coordinates up to 1e4 m, far below any wall thickness (>= 1 cm).
inline constexpr double kOnWallTolerance = 1e-3;

/// One straight piece of wall between two consecutive plan vertices. Room edges are split at
/// every vertex of any room lying on them, then identical pieces (shared walls) are merged, so
/// each piece appears once however many rooms border it.
///
/// The wall solid is the prism over a quadrilateral footprint: the piece's centre line offset by
/// +-t/2 (left = +n where n is a->b turned 90 degrees counter-clockwise), cut at each end by a
/// line chosen so that neighbouring pieces neither overlap nor leave a gap: the bisector at a
/// two-piece corner (mitre), the face of the straight wall at a T or X junction, a
/// perpendicular cut where the wall goes straight on. Where none of these is safe (junctions
/// of three or more pieces with no straight wall, corners sharper than 45 degrees) the end is
/// cut perpendicular at the vertex and a pillar covers the junction.
struct WallPiece {
  glm::dvec2 a{0.0}, b{0.0};  ///< endpoints, a < b lexicographically
  int left_room = -1;         ///< room whose interior lies left of a->b, or -1 (outside)
  int right_room = -1;        ///< room whose interior lies right of a->b, or -1
  /// Where the left (+n) and right (-n) faces start and end, metres along a->b from a.
  double a_left = 0, a_right = 0, b_left = 0, b_right = 0;
  std::vector<int> doors;  ///< doors cut into this piece, sorted along a->b
};

/// A room edge a door cuts: edge `edge` of room `room` runs from polygon[edge] to
/// polygon[edge + 1] (cyclic).
struct EdgeCut {
  int room = -1;
  std::size_t edge = 0;
  double s = 0;  ///< door centre along the edge, metres from its start vertex (geo::along)
};

/// A door of the plan as an opening in the walls.
struct DoorOpening {
  /// Room edges within kOnWallTolerance of the door centre, by room then edge index. Empty when
  /// the door is on no wall (validation refuses such a plan).
  std::vector<EdgeCut> edges;
  /// Rooms the door joins, in the order of `edges`: one for a door in an outside wall, two for
  /// a door between rooms.
  std::vector<int> rooms;
  bool exterior = false;    ///< joins one room to the outside
  int piece = -1;           ///< wall piece it is cut into (index into PlanLayout::walls), or -1
  double along = 0;         ///< centre along that piece, metres from its `a` end
  glm::dvec2 u{1, 0};       ///< unit direction of edges[0] (its room on the left)
  glm::dvec2 inward{0, 1};  ///< unit normal of edges[0] into rooms[0] (left of u)
  double width = 0, height = 0;  ///< metres, copied from the door
};

/// A pedestal's footprint: the rectangle of `size` centred at `at`, turned by `yaw` (the
/// rotation uses det::cos / det::sin, the same bits on every CPU).
struct PedestalFootprint {
  int exhibit = -1;                 ///< index into Scene::exhibits
  glm::dvec2 centre{0.0};           ///< metres
  glm::dvec2 u{1, 0};               ///< unit x axis of the pedestal (v = left of u)
  glm::dvec2 half{0.0};             ///< half extents along u and v, metres
  std::vector<glm::dvec2> corners;  ///< counter-clockwise, geo::box(centre, u, +-half)
};

/// Two room edges with both ends this close (metres) are the same edge (a wall two rooms share).
inline constexpr double kSameEdgeTolerance = 1e-9;

/// A solid stretch of one room edge between the door openings cut into it: the wall as the room
/// on its left sees it, for the consumers that model walls per room edge and grow them by their
/// own radius (fields' grid, crowd's obstacles). The stretch is [s0, s1] metres along the edge
/// from `a` in direction `u`; an end `at_vertex` is the edge's vertex (a corner or junction, where
/// the wall goes on), otherwise a door jamb. A stretch exists only where it is longer than
/// kSameEdgeTolerance (a door flush with a corner leaves none).
struct EdgeWall {
  int room = -1;          ///< index into FloorPlan::rooms
  std::size_t edge = 0;   ///< the edge runs from polygon[edge] to polygon[edge + 1] (cyclic)
  glm::dvec2 a{0.0};      ///< start vertex of the edge, metres
  glm::dvec2 u{1, 0};     ///< unit direction of the edge (the room on its left)
  double s0 = 0, s1 = 0;  ///< metres along the edge, 0 <= s0 < s1 <= edge length
  bool at_vertex0 = false, at_vertex1 = false;
  /// The same edge (either direction, kSameEdgeTolerance) belongs to an earlier room: its
  /// stretches are listed there too, so a consumer that wants each wall once skips these.
  bool shared_with_earlier_room = false;
};

struct PlanLayout {
  std::vector<WallPiece> walls;              ///< lexicographic by (a, b)
  std::vector<EdgeWall> edge_walls;          ///< by room, edge, then along the edge
  std::vector<glm::dvec2> pillars;           ///< junctions that need a pillar, lexicographic
  std::vector<DoorOpening> doors;            ///< one per plan door, in plan order
  std::vector<PedestalFootprint> pedestals;  ///< one per pedestal, in exhibit order
};

/// Computes the layout of a plan whose rooms are counter-clockwise, simple and do not overlap
/// (what validation guarantees; on other plans the result is defined but meaningless).
/// Deterministic; O(vertices^2 + doors x edges).
PlanLayout plan_layout(const FloorPlan& plan, std::span<const Exhibit> exhibits);
inline PlanLayout plan_layout(const Scene& scene) {
  return plan_layout(scene.plan, scene.exhibits);
}

/// The footprint of a pedestal (any exhibit: kind is not looked at).
PedestalFootprint pedestal_footprint(const Exhibit& e);

/// Octagonal pillar footprint around a junction, counter-clockwise, whose inscribed circle has
/// radius t/2 (so it covers every point within half a wall thickness of the junction).
std::vector<glm::dvec2> pillar_polygon(const glm::dvec2& centre, double wall_thickness);

/// Why a polygon is not a valid simple room outline, or empty when it is. `where` receives the
/// index of the offending vertex (for the JSON path), or size_t(-1) when the problem is the
/// whole outline (too few vertices, zero area).
std::string polygon_problem(const std::vector<glm::dvec2>& poly, std::size_t& where);

/// Ear-clipping triangulation of a simple counter-clockwise polygon. Returns vertex index
/// triples, each counter-clockwise, with no zero-area triangle; collinear vertices may end up
/// in no triangle (their area is zero). Deterministic; O(n^2) typical, O(n^3) worst case, and
/// always terminates (a pass that finds no ear clips the best remaining candidate).
std::vector<std::array<std::uint32_t, 3>> triangulate(const std::vector<glm::dvec2>& poly);

}  // namespace synmov
