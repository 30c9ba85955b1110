// Private 2-D geometry of the floor plan: polygon predicates, ear-clipping triangulation and
// the wall pieces that rooms share. Used by scene validation and by build_static_geometry.
// All coordinates are metres in the world x-y plane (z up).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "synmov/scene.h"

namespace synmov::plan {

/// Twice the signed area of triangle (a, b, c): > 0 when counter-clockwise. Exact sign only
/// up to double rounding; callers use named tolerances where that matters.
double orient(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c);

/// Signed area of a polygon (shoelace), > 0 when counter-clockwise, square metres.
double signed_area(const std::vector<glm::dvec2>& poly);

/// True when the closed segments [a, b] and [c, d] share at least one point (exact predicates
/// on doubles, touching and collinear overlap included).
bool segments_intersect(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c,
                        const glm::dvec2& d);

/// Euclidean distance from p to the closed segment [a, b], metres.
double point_segment_distance(const glm::dvec2& p, const glm::dvec2& a, const glm::dvec2& b);

/// Distance between two closed segments (0 when they intersect), metres.
double segment_segment_distance(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c,
                                const glm::dvec2& d);

/// Even-odd point-in-polygon test; points exactly on the boundary may go either way.
bool point_in_polygon(const glm::dvec2& p, const std::vector<glm::dvec2>& poly);

/// Distance from p to the boundary of the polygon, metres.
double distance_to_boundary(const glm::dvec2& p, const std::vector<glm::dvec2>& poly);

/// Distance between a convex polygon (e.g. a pedestal footprint) and a segment; 0 when they
/// overlap (the segment crosses or lies inside the polygon).
double convex_segment_distance(const std::vector<glm::dvec2>& convex, const glm::dvec2& a,
                               const glm::dvec2& b);

/// Why a polygon is not a valid simple room outline, or empty when it is. `where` receives the
/// index of the offending vertex (for the JSON path), or size_t(-1) when the problem is the
/// whole outline (too few vertices, zero area).
std::string polygon_problem(const std::vector<glm::dvec2>& poly, std::size_t& where);

/// Ear-clipping triangulation of a simple counter-clockwise polygon. Returns vertex index
/// triples, each counter-clockwise, with no zero-area triangle; collinear vertices may end up
/// in no triangle (their area is zero). Deterministic; O(n^2) typical, O(n^3) worst case, and
/// always terminates (a pass that finds no ear clips the best remaining candidate).
std::vector<std::array<std::uint32_t, 3>> triangulate(const std::vector<glm::dvec2>& poly);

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

struct WallLayout {
  std::vector<WallPiece> pieces;    ///< lexicographic by (a, b)
  std::vector<glm::dvec2> pillars;  ///< junctions that need a pillar, lexicographic
};

/// Computes the wall pieces of a plan whose rooms are counter-clockwise, simple and do not
/// overlap. Deterministic. Pillar radius: see pillar_polygon.
WallLayout wall_layout(const FloorPlan& plan, double on_wall_tolerance);

/// Octagonal pillar footprint around a junction, counter-clockwise, whose inscribed circle has
/// radius t/2 (so it covers every point within half a wall thickness of the junction).
std::vector<glm::dvec2> pillar_polygon(const glm::dvec2& centre, double wall_thickness);

/// Parameter of the projection of p on a->b, in metres from a.
double along(const glm::dvec2& p, const glm::dvec2& a, const glm::dvec2& b);

}  // namespace synmov::plan
