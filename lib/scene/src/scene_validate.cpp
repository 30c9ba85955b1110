// Semantic scene validation: references, uniqueness and geometry. Runs after JSON parsing and
// again in build_static_geometry (scenes may be built in code), so the geometry builder only
// ever sees plans it can handle.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include "scene_internal.h"
#include "synmov/base/detmath.h"
#include "synmov/base/geometry2d.h"
#include "synmov/scene/loader.h"
#include "synmov/scene/plan_layout.h"
#include "synmov/scene/plan_router.h"
#include "synmov/scene/static_geometry.h"

namespace synmov::scene_detail {

namespace {

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string fmt(const glm::dvec2& p) {
  return "(" + fmt(p.x) + ", " + fmt(p.y) + ")";
}
std::string fmt(const glm::dvec3& p) {
  return "(" + fmt(p.x) + ", " + fmt(p.y) + ", " + fmt(p.z) + ")";
}

bool finite2(const glm::dvec2& v) {
  return std::isfinite(v.x) && std::isfinite(v.y);
}
bool finite3(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Clearance along an edge from its vertex v to where the inner wall faces of the edge and its
// neighbour meet, metres: (t/2) / tan(theta/2) for the interior angle theta, at least t/2.
double corner_clearance(const glm::dvec2& v, const glm::dvec2& along_edge, const glm::dvec2& other,
                        double half_t, bool ccw_from_edge) {
  const glm::dvec2 a = along_edge - v, b = other - v;
  const double c = a.x * b.y - a.y * b.x, d = glm::dot(a, b);
  double theta = det::atan2(ccw_from_edge ? c : -c, d);
  if (theta <= 0.0) theta += 2.0 * 3.14159265358979323846;
  const double tn = det::tan(0.5 * theta);
  return tn > 0.0 ? std::max(half_t, half_t / tn) : half_t;
}

}  // namespace

bool painting_fits(const Exhibit& e, const std::vector<glm::dvec2>& poly, std::size_t edge,
                   double wall_thickness) {
  const std::size_t n = poly.size();
  if (n < 3 || edge >= n) return false;
  const glm::dvec2 prev = poly[(edge + n - 1) % n], p = poly[edge], q = poly[(edge + 1) % n],
                   next = poly[(edge + 2) % n];
  if (geo::point_segment_distance(e.at, p, q) >= kOnWallTolerance) return false;
  const double half_t = 0.5 * wall_thickness, s = geo::along(e.at, p, q), len = glm::length(q - p);
  // Interior angle at p: from p->q counter-clockwise to p->prev; at q: from q->next to q->p.
  const double lo = corner_clearance(p, q, prev, half_t, true);
  const double hi = corner_clearance(q, next, p, half_t, true);
  return s - 0.5 * e.size.x >= lo && s + 0.5 * e.size.x <= len - hi;
}

namespace {

class Validator {
 public:
  explicit Validator(Scene& s) : s_(s), plan_(s.plan), t_(s.plan.wall_thickness) {}

  void run() {
    check_plan_numbers();
    check_rooms();
    check_room_overlaps();
    layout_ = plan_layout(s_);
    check_doors();
    check_wall_layout();
    check_exhibits();
    check_lights();
    check_cameras();
    check_groups();
    check_people();
  }

 private:
  Scene& s_;
  FloorPlan& plan_;
  double t_;
  PlanLayout layout_;        // computed once the rooms are valid and counter-clockwise
  mutable long people_ = 0;  // people counted so far (groups, then placed people)

  // Labels and taste keys are free text from the file: escaped like the loader's messages.
  [[noreturn]] void fail(const std::string& path, const std::string& reason) const {
    throw SceneError(s_.source, printable(path), printable(reason));
  }

  template <class T>
  void unique_ids(const std::vector<T>& items, const std::string& path) const {
    if (items.size() > kMaxEntities)
      fail(path,
           std::to_string(items.size()) + " entries; the limit is " + std::to_string(kMaxEntities));
    std::map<std::string, std::size_t> seen;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string p = path + "/" + std::to_string(i) + "/id";
      if (std::string problem = id_problem(items[i].id); !problem.empty()) fail(p, problem);
      const auto [it, fresh] = seen.emplace(items[i].id, i);
      if (!fresh)
        fail(p, "duplicate id '" + items[i].id + "' (also " + path + "/" +
                    std::to_string(it->second) + ")");
    }
  }

  int room_index(const std::string& id) const {
    for (std::size_t i = 0; i < plan_.rooms.size(); ++i)
      if (plan_.rooms[i].id == id) return int(i);
    return -1;
  }

  // Index of the first room containing p (x-y), or -1.
  int room_containing(const glm::dvec2& p) const {
    for (std::size_t i = 0; i < plan_.rooms.size(); ++i)
      if (geo::point_in_polygon(p, plan_.rooms[i].polygon)) return int(i);
    return -1;
  }

  // Smallest distance from p to any room edge (any wall centre line), metres.
  double wall_distance(const glm::dvec2& p) const {
    double d = INFINITY;
    for (const Room& r : plan_.rooms) d = std::min(d, geo::distance_to_boundary(p, r.polygon));
    return d;
  }

  void check_plan_numbers() const {
    if (!(plan_.wall_height >= kMinSize && plan_.wall_height <= 100.0))
      fail("/floor_plan/wall_height",
           "wall_height must be in [0.001, 100] m (got " + fmt(plan_.wall_height) + ")");
    if (!(plan_.wall_thickness >= 0.01 && plan_.wall_thickness <= 2.0))
      fail("/floor_plan/wall_thickness",
           "wall_thickness must be in [0.01, 2] m (got " + fmt(plan_.wall_thickness) + ")");
    if (!(s_.fps >= kMinFps && s_.fps <= kMaxFps))
      fail("/fps", "fps must be in [1, 1000] (got " + fmt(s_.fps) +
                       "): people are stepped once a frame, and a step longer than 1 s walks "
                       "them through walls");
    for (int c = 0; c < 3; ++c)
      if (!(s_.ambient[c] >= 0.0f && s_.ambient[c] <= float(kMaxIntensity)))
        fail("/ambient", "ambient must be in [0, 1e6]");
  }

  void check_rooms() const {
    const std::string base = "/floor_plan/rooms";
    if (plan_.rooms.empty()) fail(base, "the floor plan has no rooms");
    unique_ids(plan_.rooms, base);
    std::size_t total = 0;
    for (std::size_t i = 0; i < plan_.rooms.size(); ++i) {
      Room& room = plan_.rooms[i];
      const std::string path = base + "/" + std::to_string(i) + "/polygon";
      if (room.polygon.size() > kMaxPolygonVertices)
        fail(path, "room outline has " + std::to_string(room.polygon.size()) +
                       " vertices; the limit is " + std::to_string(kMaxPolygonVertices));
      total += room.polygon.size();
      if (total > kMaxTotalRoomVertices)
        fail(path, "the rooms have more than " + std::to_string(kMaxTotalRoomVertices) +
                       " vertices in total");
      for (std::size_t v = 0; v < room.polygon.size(); ++v)
        if (!finite2(room.polygon[v]) || std::fabs(room.polygon[v].x) > kMaxCoordinate ||
            std::fabs(room.polygon[v].y) > kMaxCoordinate)
          fail(path + "/" + std::to_string(v), "vertex is not finite or beyond 1e4 m");
      const std::string rp = base + "/" + std::to_string(i);
      for (const auto& [key, albedo] : {std::pair{"/floor_albedo", room.floor_albedo},
                                        std::pair{"/wall_albedo", room.wall_albedo},
                                        std::pair{"/ceiling_albedo", room.ceiling_albedo}})
        for (int c = 0; c < 3; ++c)
          if (!(albedo[c] >= 0.0f && albedo[c] <= 1.0f)) fail(rp + key, "albedo must be in [0, 1]");
      std::size_t where = 0;
      const std::string problem = polygon_problem(room.polygon, where);
      if (!problem.empty())
        fail(where == std::size_t(-1) ? path : path + "/" + std::to_string(where),
             "room '" + room.id + "': " + problem);
      // The rest of synmov relies on counter-clockwise outlines (interior on the left).
      if (geo::signed_area(room.polygon) < 0.0)
        std::reverse(room.polygon.begin(), room.polygon.end());
    }
  }

  void check_room_overlaps() const {
    const auto& rooms = plan_.rooms;
    const double tol = kOnWallTolerance;
    for (std::size_t i = 0; i < rooms.size(); ++i) {
      const auto& P = rooms[i].polygon;
      const std::string path = "/floor_plan/rooms/" + std::to_string(i) + "/polygon";
      const auto tris = triangulate(P);
      for (std::size_t j = 0; j < rooms.size(); ++j) {
        if (j == i) continue;
        const auto& Q = rooms[j].polygon;
        for (std::size_t a = 0; a < P.size(); ++a) {
          const glm::dvec2 p = P[a];
          // Vertices closer than the tolerance but not equal make slivers of wall.
          for (const glm::dvec2& q : Q)
            if (p != q && glm::length(p - q) < tol)
              fail(path + "/" + std::to_string(a),
                   "vertex " + fmt(p) + " of room '" + rooms[i].id + "' is within 1 mm of vertex " +
                       fmt(q) + " of room '" + rooms[j].id + "'; make shared vertices equal");
          if (geo::point_in_polygon(p, Q) && geo::distance_to_boundary(p, Q) > tol)
            fail(path + "/" + std::to_string(a), "vertex " + fmt(p) + " of room '" + rooms[i].id +
                                                     "' lies inside room '" + rooms[j].id +
                                                     "' (rooms overlap)");
          if (j < i) continue;
          const glm::dvec2 p1 = P[(a + 1) % P.size()];
          const glm::dvec2 dp = glm::normalize(p1 - p);
          for (std::size_t b = 0; b < Q.size(); ++b) {
            const glm::dvec2 q = Q[b], q1 = Q[(b + 1) % Q.size()];
            const glm::dvec2 dq = glm::normalize(q1 - q);
            // Signed distances of each segment's ends from the other's line: a proper crossing
            // has both pairs on strictly opposite sides, beyond the tolerance.
            const double s0 = dp.x * (q.y - p.y) - dp.y * (q.x - p.x);
            const double s1 = dp.x * (q1.y - p.y) - dp.y * (q1.x - p.x);
            const double r0 = dq.x * (p.y - q.y) - dq.y * (p.x - q.x);
            const double r1 = dq.x * (p1.y - q.y) - dq.y * (p1.x - q.x);
            if (((s0 > tol && s1 < -tol) || (s0 < -tol && s1 > tol)) &&
                ((r0 > tol && r1 < -tol) || (r0 < -tol && r1 > tol)))
              fail(path + "/" + std::to_string(a),
                   "edge " + std::to_string(a) + " of room '" + rooms[i].id + "' crosses edge " +
                       std::to_string(b) + " of room '" + rooms[j].id + "' (rooms overlap)");
          }
        }
        // Equal or nested outlines share every vertex with a boundary: test an interior point.
        if (!tris.empty()) {
          const glm::dvec2 c = (P[tris[0][0]] + P[tris[0][1]] + P[tris[0][2]]) / 3.0;
          if (geo::point_in_polygon(c, Q) && geo::distance_to_boundary(c, Q) > tol)
            fail(path, "room '" + rooms[i].id + "' overlaps room '" + rooms[j].id + "'");
        }
      }
    }
  }

  // Edges of room `only_room` whose segment the point lies on (paintings; doors are matched
  // to edges by the plan layout).
  struct EdgeHit {
    int room;
    std::size_t edge;
    glm::dvec2 a, b;
    double s, len;  // position of the point along a->b and edge length, metres
  };
  std::vector<EdgeHit> edges_through(const glm::dvec2& p, int only_room) const {
    std::vector<EdgeHit> hits;
    const auto& poly = plan_.rooms[only_room].polygon;
    for (std::size_t e = 0; e < poly.size(); ++e) {
      const glm::dvec2 a = poly[e], b = poly[(e + 1) % poly.size()];
      if (geo::point_segment_distance(p, a, b) < kOnWallTolerance)
        hits.push_back({only_room, e, a, b, geo::along(p, a, b), glm::length(b - a)});
    }
    return hits;
  }

  // The endpoints of a door opening's cut edge k.
  std::pair<glm::dvec2, glm::dvec2> edge_ends(const EdgeCut& c) const {
    const auto& poly = plan_.rooms[c.room].polygon;
    return {poly[c.edge], poly[(c.edge + 1) % poly.size()]};
  }

  // Position of door `o` along room edge (room, edge) when it cuts that edge.
  const EdgeCut* cut_of(std::size_t o, int room, std::size_t edge) const {
    for (const EdgeCut& c : layout_.doors[o].edges)
      if (c.room == room && c.edge == edge) return &c;
    return nullptr;
  }

  // The wall piece door d is cut into ends at every junction on its wall (a vertex of any room
  // lying on it): the opening plus half a wall thickness each side must fit in the piece.
  void check_door_junctions(std::size_t d) const {
    const Door& door = plan_.doors[d];
    const DoorOpening& opening = layout_.doors[d];
    const std::string path = "/floor_plan/doors/" + std::to_string(d);
    const double half_t = 0.5 * t_;
    if (opening.piece < 0)
      fail(path + "/width",
           "door '" + door.id + "' opening crosses the wall junction at " + fmt(door.at));
    const WallPiece& w = layout_.walls[opening.piece];
    const double lo = opening.along - 0.5 * door.width, hi = opening.along + 0.5 * door.width;
    if (lo - half_t < 0.0 || hi + half_t > glm::length(w.b - w.a))
      fail(path + "/width", "door '" + door.id + "' opening crosses the wall junction at " +
                                fmt(lo - half_t < 0.0 ? w.a : w.b));
  }

  void check_doors() const {
    const std::string base = "/floor_plan/doors";
    unique_ids(plan_.doors, base);
    const double half_t = 0.5 * t_;
    for (std::size_t d = 0; d < plan_.doors.size(); ++d) {
      const Door& door = plan_.doors[d];
      const std::string path = base + "/" + std::to_string(d);
      if (!finite2(door.at)) fail(path + "/at", "door position is not finite");
      if (!(door.width >= kMinSize && door.width <= 100.0))
        fail(path + "/width", "door width must be in [0.001, 100] m (got " + fmt(door.width) + ")");
      if (!(door.height >= kMinSize)) fail(path + "/height", "door height must be >= 0.001 m");
      if (door.height > plan_.wall_height)
        fail(path + "/height", "door '" + door.id + "' is taller (" + fmt(door.height) +
                                   " m) than the wall (" + fmt(plan_.wall_height) + " m)");
      const DoorOpening& opening = layout_.doors[d];
      if (opening.edges.empty())
        fail(path + "/at", "door '" + door.id + "' at " + fmt(door.at) +
                               " is not on any wall (its centre must lie within 1 mm of a "
                               "room edge)");
      for (const EdgeCut& h : opening.edges) {
        const std::string room = plan_.rooms[h.room].id;
        const auto [a, b] = edge_ends(h);
        const double len = glm::length(b - a);
        // The opening plus half a wall thickness each side must fit in the edge, so the
        // perpendicular walls at its ends leave it clear.
        const double lo = h.s - 0.5 * door.width, hi = h.s + 0.5 * door.width;
        if (lo < half_t || hi > len - half_t)
          fail(path + "/width", "door '" + door.id + "' (" + fmt(door.width) +
                                    " m wide) does not fit inside its wall segment (edge " +
                                    std::to_string(h.edge) + " of room '" + room + "', " +
                                    fmt(len) +
                                    " m long, minus half the wall thickness at "
                                    "each end)");
        if (&h == &opening.edges.front()) check_door_junctions(d);
      }
      for (const EdgeCut& h : opening.edges)
        for (std::size_t o = 0; o < d; ++o) {
          const EdgeCut* other = cut_of(o, h.room, h.edge);
          if (!other) continue;
          const double w_o = plan_.doors[o].width;
          if (other->s + 0.5 * w_o > h.s - 0.5 * door.width &&
              other->s - 0.5 * w_o < h.s + 0.5 * door.width)
            fail(path + "/at", "door '" + door.id + "' overlaps door '" + plan_.doors[o].id + "'");
        }
    }
  }

  // The wall solids as build_static_geometry will make them: every piece must be longer than
  // its end cuts, and every door opening must lie between them.
  void check_wall_layout() const {
    // Below this a wall solid would be a sliver, metres.
    constexpr double kMinSolidLength = 1e-3;
    for (const WallPiece& w : layout_.walls) {
      if (w.b_left - w.a_left < kMinSolidLength || w.b_right - w.a_right < kMinSolidLength) {
        const int r = w.left_room >= 0 ? w.left_room : w.right_room;
        fail("/floor_plan/rooms/" + std::to_string(r) + "/polygon",
             "the wall from " + fmt(w.a) + " to " + fmt(w.b) +
                 " is too short for the wall corners at its ends (room '" + plan_.rooms[r].id +
                 "')");
      }
      for (int di : w.doors) {
        const Door& door = plan_.doors[di];
        const double s = layout_.doors[di].along;
        if (s - 0.5 * door.width < std::max(w.a_left, w.a_right) - kOnWallTolerance ||
            s + 0.5 * door.width > std::min(w.b_left, w.b_right) + kOnWallTolerance)
          fail("/floor_plan/doors/" + std::to_string(di) + "/width",
               "door '" + door.id +
                   "' does not fit inside its wall segment between the wall "
                   "corners at " +
                   fmt(w.a) + " and " + fmt(w.b));
      }
    }
  }

  // The region kept clear in front of and behind a door: its opening, extended through the
  // wall and kDoorClearance beyond each face.
  std::vector<glm::dvec2> door_zone(const Door& door, const DoorOpening& opening) const {
    const double hn = 0.5 * t_ + kDoorClearance;
    return geo::box(door.at, opening.u, -0.5 * door.width, 0.5 * door.width, -hn, hn);
  }

  void check_exhibits() const {
    unique_ids(s_.exhibits, "/exhibits");
    const double half_t = 0.5 * t_;
    // Paintings already placed: (edge start, edge end, interval) for overlap checks.
    struct Hung {
      glm::dvec2 a, b;
      double lo, hi;
      std::size_t index;
    };
    std::vector<Hung> hung;
    // Keep-clear zone of each door (doors are on a wall by now), computed once: exhibits x
    // doors x room edges would be cubic.
    std::vector<std::vector<glm::dvec2>> zones;
    for (std::size_t d = 0; d < plan_.doors.size(); ++d) {
      SYNMOV_INVARIANT(!layout_.doors[d].edges.empty(), "validated_door_on_wall");
      zones.push_back(door_zone(plan_.doors[d], layout_.doors[d]));
    }
    std::size_t next_pedestal = 0;  // layout_.pedestals is in exhibit order
    for (std::size_t i = 0; i < s_.exhibits.size(); ++i) {
      const Exhibit& e = s_.exhibits[i];
      const std::string path = "/exhibits/" + std::to_string(i);
      const int r = room_index(e.room);
      if (r < 0) fail(path + "/room", "exhibit '" + e.id + "': unknown room '" + e.room + "'");
      const Room& room = plan_.rooms[r];
      if (!finite2(e.at)) fail(path + "/at", "position is not finite");
      if (!(e.size.x >= kMinSize && e.size.y >= kMinSize && e.size.x <= 100.0 && e.size.y <= 100.0))
        fail(path + "/size", "size must be in [0.001, 100] m");
      if (!(e.height >= kMinSize)) fail(path + "/height", "height must be >= 0.001 m");
      // The loader's bound: det::cos / det::sin reduce angles accurately below 1e6 rad.
      if (!(std::fabs(e.yaw) <= 1000.0)) fail(path + "/yaw", "yaw must be in [-1000, 1000] rad");
      for (int c = 0; c < 3; ++c)
        if (!(e.albedo[c] >= 0.0f && e.albedo[c] <= 1.0f))
          fail(path + "/albedo", "albedo must be in [0, 1]");
      if (e.kind == ExhibitKind::Pedestal) {
        if (e.height > plan_.wall_height)
          fail(path + "/height", "pedestal '" + e.id + "' is taller than the wall");
        const PedestalFootprint& pf = layout_.pedestals[next_pedestal++];
        SYNMOV_INVARIANT(pf.exhibit == int(i), "pedestal_footprints_in_exhibit_order");
        const std::vector<glm::dvec2>& fp = pf.corners;
        glm::dvec2 fp_lo = fp[0], fp_hi = fp[0];
        for (const glm::dvec2& c : fp) fp_lo = glm::min(fp_lo, c), fp_hi = glm::max(fp_hi, c);
        for (const glm::dvec2& c : fp)
          if (!geo::point_in_polygon(c, room.polygon))
            fail(path + "/at", "pedestal '" + e.id + "' footprint corner " + fmt(c) +
                                   " is outside its room '" + e.room + "'");
        for (const Room& other : plan_.rooms)
          for (std::size_t k = 0; k < other.polygon.size(); ++k) {
            const glm::dvec2 a = other.polygon[k],
                             b = other.polygon[(k + 1) % other.polygon.size()];
            // Cheap box rejection first: pedestals x walls is the largest product here.
            if (std::min(a.x, b.x) > fp_hi.x + half_t || std::max(a.x, b.x) < fp_lo.x - half_t ||
                std::min(a.y, b.y) > fp_hi.y + half_t || std::max(a.y, b.y) < fp_lo.y - half_t)
              continue;
            if (geo::segment_convex_distance(a, b, fp) < half_t)
              fail(path + "/at", "pedestal '" + e.id + "' is inside a wall (edge " +
                                     std::to_string(k) + " of room '" + other.id + "')");
          }
        for (std::size_t d = 0; d < plan_.doors.size(); ++d) {
          const auto& zone = zones[d];
          glm::dvec2 z_lo = zone[0], z_hi = zone[0];
          for (const glm::dvec2& c : zone) z_lo = glm::min(z_lo, c), z_hi = glm::max(z_hi, c);
          if (z_lo.x > fp_hi.x || z_hi.x < fp_lo.x || z_lo.y > fp_hi.y || z_hi.y < fp_lo.y)
            continue;
          bool overlap = false;
          for (std::size_t k = 0; k < 4 && !overlap; ++k)
            overlap = geo::segment_convex_distance(zone[k], zone[(k + 1) % 4], fp) == 0.0;
          for (const glm::dvec2& c : zone) overlap = overlap || geo::point_in_polygon(c, fp);
          for (const glm::dvec2& c : fp) overlap = overlap || geo::point_in_polygon(c, zone);
          if (overlap)
            fail(path + "/at", "pedestal '" + e.id + "' overlaps door '" + plan_.doors[d].id +
                                   "' (its opening and 0.3 m either side are kept clear)");
        }
      } else {
        const auto hits = edges_through(e.at, r);
        if (hits.empty())
          fail(path + "/at", "painting '" + e.id + "' at " + fmt(e.at) +
                                 " is not on a wall of its room '" + e.room + "'");
        const EdgeHit* fit = nullptr;
        for (const EdgeHit& h : hits)
          if (!fit && painting_fits(e, room.polygon, h.edge, t_)) fit = &h;
        if (!fit)
          fail(path + "/size",
               "painting '" + e.id + "' (" + fmt(e.size.x) + " m wide) does not fit on its wall");
        const double bottom = e.height - 0.5 * e.size.y, top = e.height + 0.5 * e.size.y;
        if (!(bottom > 0.0 && top < plan_.wall_height))
          fail(path + "/height", "painting '" + e.id + "' spans z = " + fmt(bottom) + " to " +
                                     fmt(top) + " m, outside the wall (0 to " +
                                     fmt(plan_.wall_height) + " m)");
        const double lo = fit->s - 0.5 * e.size.x, hi = fit->s + 0.5 * e.size.x;
        for (std::size_t d = 0; d < plan_.doors.size(); ++d) {
          const Door& door = plan_.doors[d];
          const EdgeCut* cut = cut_of(d, r, fit->edge);
          if (!cut) continue;
          const double sd = cut->s;
          if (sd + 0.5 * door.width > lo && sd - 0.5 * door.width < hi && bottom < door.height)
            fail(path + "/at", "painting '" + e.id + "' overlaps door '" + door.id + "'");
        }
        for (const Hung& h : hung) {
          if (h.a != fit->a || h.b != fit->b) continue;
          const Exhibit& o = s_.exhibits[h.index];
          const double ob = o.height - 0.5 * o.size.y, ot = o.height + 0.5 * o.size.y;
          if (h.hi > lo && h.lo < hi && ot > bottom && ob < top)
            fail(path + "/at", "painting '" + e.id + "' overlaps painting '" + o.id + "'");
        }
        hung.push_back({fit->a, fit->b, lo, hi, i});
      }
    }
  }

  // A point is inside the building when it is inside some room (x-y) and between the floor
  // and the ceiling.
  bool inside_building(const glm::dvec3& p) const {
    return room_containing(glm::dvec2(p)) >= 0 && p.z > 0.0 && p.z < plan_.wall_height;
  }

  void check_lights() const {
    unique_ids(s_.lights, "/lights");
    if (s_.lights.size() > std::size_t(kMaxBakedLights))
      fail("/lights", std::to_string(s_.lights.size()) + " lights; at most " +
                          std::to_string(kMaxBakedLights) +
                          " are supported (each is baked and has one bit of the shadow mask)");
    for (std::size_t i = 0; i < s_.lights.size(); ++i) {
      const PointLight& l = s_.lights[i];
      const std::string path = "/lights/" + std::to_string(i);
      if (!finite3(l.position)) fail(path + "/position", "position is not finite");
      if (!inside_building(l.position))
        fail(path + "/position", "light '" + l.id + "' at " + fmt(l.position) +
                                     " is outside the building (every room, 0 < z < wall "
                                     "height)");
      // Inside a wall solid it would light both rooms through the wall (docs/scene-format.md).
      if (wall_distance(glm::dvec2(l.position)) < 0.5 * t_)
        fail(path + "/position", "light '" + l.id + "' at " + fmt(l.position) +
                                     " is inside a wall (closer than half the wall thickness "
                                     "to a wall centre line)");
      for (int c = 0; c < 3; ++c)
        if (!(l.intensity[c] >= 0.0f && l.intensity[c] <= float(kMaxIntensity)))
          fail(path + "/intensity", "intensity must be in [0, 1e6]");
      if (!(l.constant >= 0.0f && l.linear >= 0.0f && l.quadratic >= 0.0f &&
            l.constant + l.linear + l.quadratic > 0.0f) ||
          !std::isfinite(l.constant + l.linear + l.quadratic))
        fail(path + "/attenuation", "attenuation must be >= 0, finite and not all zero");
      if (!(l.radius >= kMinLightRadius && l.radius <= 1.0e30))
        fail(path + "/radius", "radius must be a number >= 1 mm");
    }
  }

  void check_cameras() const {
    unique_ids(s_.cameras, "/cameras");
    for (std::size_t i = 0; i < s_.cameras.size(); ++i) {
      const Camera& c = s_.cameras[i];
      const std::string path = "/cameras/" + std::to_string(i);
      if (c.width <= 0 || c.width > kMaxImageSide)
        fail(path + "/width", "width must be in [1, " + std::to_string(kMaxImageSide) + "] pixels");
      if (c.height <= 0 || c.height > kMaxImageSide)
        fail(path + "/height",
             "height must be in [1, " + std::to_string(kMaxImageSide) + "] pixels");
      if (!(c.fx > 0.0 && c.fx <= 1e7)) fail(path + "/K/0", "fx must be > 0");
      if (!(c.fy > 0.0 && c.fy <= 1e7)) fail(path + "/K/1", "fy must be > 0");
      if (!std::isfinite(c.cx)) fail(path + "/K/2", "cx is not finite");
      if (!std::isfinite(c.cy)) fail(path + "/K/3", "cy is not finite");
      if (!(c.near > 0.0 && c.near <= 100.0)) fail(path + "/near", "near must be in (0, 100] m");
      for (double k : c.distortion)
        if (!std::isfinite(k)) fail(path + "/distortion", "distortion is not finite");
      // The lens is applied to the pixels (docs/lens.md): its model must be one-to-one over
      // the image.
      if (const std::string lens = c.lens_problem(); !lens.empty())
        fail(path + "/distortion", "camera '" + c.id + "': impossible camera: " + lens);
      double err = 0.0;
      const glm::dmat3 RRt = c.R * glm::transpose(c.R);
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const double e = std::fabs(RRt[a][b] - (a == b ? 1.0 : 0.0));
          err = std::isnan(e) ? INFINITY : std::max(err, e);
        }
      if (!(err <= kOrthonormalTolerance))
        fail(path + "/R", "R is not orthonormal (max |R R^T - I| = " + fmt(err) + " > 1e-6)");
      if (!(glm::determinant(c.R) > 0.0))
        fail(path + "/R", "R has determinant -1 (a reflection, not a rotation)");
      if (!finite3(c.t)) fail(path + "/t", "t is not finite");
      const glm::dvec3 centre = c.centre();
      if (!inside_building(centre))
        fail(path, "camera '" + c.id + "' centre " + fmt(centre) +
                       " is outside every room (or below the floor / above the ceiling)");
      if (wall_distance(glm::dvec2(centre)) < 0.5 * t_)
        fail(path, "camera '" + c.id + "' centre " + fmt(centre) + " is inside a wall");
    }
  }

  // Every person gets a 16-bit instance id (groups' visitors first, then placed people).
  void count_people(long n, const std::string& path) const {
    people_ += n;
    if (people_ > kMaxPeople)
      fail(path,
           "the scene has more than 65535 people (group sizes plus placed people): "
           "instance ids are 16 bit");
  }

  void check_groups() const {
    unique_ids(s_.groups, "/groups");
    for (std::size_t i = 0; i < s_.groups.size(); ++i) {
      const VisitorGroup& g = s_.groups[i];
      const std::string path = "/groups/" + std::to_string(i);
      if (g.size < 1 || g.size > 1000) fail(path + "/size", "size must be in [1, 1000] visitors");
      count_people(g.size, path + "/size");
      for (const auto& [label, w] : g.tastes)
        if (!(w >= 0.0 && w <= 1.0))
          fail(path + "/tastes/" + pointer_token(label), "taste weight must be in [0, 1]");
      if (!(g.entry_time >= 0.0 && g.entry_time <= kMaxSceneSeconds))
        fail(path + "/entry_time", "entry_time must be in [0, 1e6] s");
      if (!(g.time_budget > 0.0 && g.time_budget <= kMaxSceneSeconds))
        fail(path + "/time_budget", "time_budget must be in (0, 1e6] s");
      if (!(g.speed > 0.0 && g.speed <= kMaxSpeed))
        fail(path + "/speed", "speed must be in (0, 10] m/s");
      // Empty tastes like every exhibit alike; tastes that name no exhibit's label would leave
      // the group with nowhere to go (the crowd refuses it only once a render has begun).
      if (!g.tastes.empty()) {
        bool likes_one = false;
        for (const Exhibit& e : s_.exhibits)
          for (const std::string& label : e.labels) {
            const auto it = g.tastes.find(label);
            likes_one = likes_one || (it != g.tastes.end() && it->second > 0.0);
          }
        if (!likes_one) {
          std::string names;
          for (const auto& [label, w] : g.tastes) names += (names.empty() ? "" : ", ") + label;
          fail(path + "/tastes", "group '" + g.id + "' likes no exhibit: no exhibit has a label " +
                                     "among its tastes (" + names + ") with a weight > 0");
        }
      }
      bool found = false;
      for (const Door& d : plan_.doors) found = found || d.id == g.entry_door;
      if (!found)
        fail(path + "/entry_door",
             "group '" + g.id + "': unknown entry_door '" + g.entry_door + "'");
    }
  }

  void check_people() const {
    unique_ids(s_.people, "/people");
    bool walking = false;
    for (std::size_t i = 0; i < s_.people.size(); ++i) {
      const PersonPlacement& p = s_.people[i];
      const std::string path = "/people/" + std::to_string(i);
      count_people(1, path);
      if (!finite2(p.at)) fail(path + "/at", "position is not finite");
      if (!std::isfinite(p.heading)) fail(path + "/heading", "heading is not finite");
      if (!finite2(p.velocity) || glm::length(p.velocity) > kMaxSpeed)
        fail(path + "/velocity", "velocity must be finite, at most 10 m/s");
      if (room_containing(p.at) < 0)
        fail(path + "/at", "person '" + p.id + "' at " + fmt(p.at) + " is outside every room");
      if (wall_distance(p.at) < 0.5 * t_ + kPersonRadius)
        fail(path + "/at",
             "person '" + p.id + "' at " + fmt(p.at) + " is closer than 0.25 m to a wall face");
      if (!p.route.empty() && glm::length(p.velocity) > 0.0)
        fail(path + "/route", "person '" + p.id + "' has both a velocity and a route");
      if (p.route.size() > kMaxRouteWaypoints)
        fail(path + "/route", "person '" + p.id + "' has more than 256 waypoints");
      if (!p.route.empty() && !(p.speed > 0.0 && p.speed <= kMaxSpeed))
        fail(path + "/speed", "person '" + p.id + "': speed must be in (0, 10] m/s");
      for (std::size_t k = 0; k < p.route.size(); ++k)
        if (!finite2(p.route[k]))
          fail(path + "/route/" + std::to_string(k),
               "person '" + p.id + "': waypoint is not finite");
      walking = walking || !p.route.empty() || glm::length(p.velocity) > 0.0;
    }
    // Routes are checked on the plan they walk (waypoints standable and reachable): the same
    // tracks the World then follows.
    if (walking) person_tracks(s_, PlanRouter(s_, kPlacedPersonRadius));
  }
};

}  // namespace

void validate_scene(Scene& scene) {
  Validator(scene).run();
}

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7f) {
      out += ch;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", unsigned(c));
      out += buf;
    }
  }
  return out;
}

}  // namespace synmov::scene_detail

namespace synmov {

std::string id_problem(std::string_view id) {
  using scene_detail::kMaxIdLength;
  if (id.empty()) return "id must not be empty";
  if (id.size() > kMaxIdLength)
    return "id is " + std::to_string(id.size()) + " bytes; the limit is " +
           std::to_string(kMaxIdLength);
  bool allowed = true;
  for (const char ch : id) {
    const auto c = static_cast<unsigned char>(ch);
    const bool alnum = (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
    allowed = allowed && (alnum || c == '_' || c == '-' || c == '.');
  }
  const std::string quoted = "'" + scene_detail::printable(id) + "'";
  if (!allowed) return "id " + quoted + " may only contain letters, digits, '_', '-' and '.'";
  if (id.front() == '.')
    return "id " + quoted + " must not start with '.' (ids become file and folder names)";
  return "";
}

}  // namespace synmov
