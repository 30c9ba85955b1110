// FloorGrid: walls, doors and pedestals of a floor plan rasterized into free cells, and the
// convex corners of the free space (where shortest paths and secondary interest rays bend).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "geometry.h"
#include "grid_detail.h"
#include "synmov/fields.h"

namespace synmov::fields {

using namespace detail;

namespace {

/// Offset in metres of the probe points used to classify directions around a corner.
constexpr double kProbe = 1e-6;
/// A raster box is grown by this factor over the one-cell minimum so that ties at exactly half a
/// cell still mark the cell.
constexpr double kRasterPad = 1.0 + 1e-6;

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string fmt(glm::dvec2 p) {
  return "(" + fmt(p.x) + ", " + fmt(p.y) + ")";
}

bool finite2(glm::dvec2 p) {
  return std::isfinite(p.x) && std::isfinite(p.y);
}

/// Marks the cell centres of row-interval [x0, x1] (closed when `closed`, else [x0, x1)).
void mark_span(std::vector<std::uint8_t>& mask, int nx, int j, double ox, double h, double x0,
               double x1, bool closed) {
  int i0 = int(std::ceil((x0 - ox) / h - 0.5));
  double f1 = (x1 - ox) / h - 0.5;
  int i1 = closed ? int(std::floor(f1)) : int(std::ceil(f1)) - 1;
  i0 = std::max(i0, 0);
  i1 = std::min(i1, nx - 1);
  for (int i = i0; i <= i1; ++i) mask[std::size_t(j) * nx + i] = 1;
}

}  // namespace

namespace detail {

PaintingWall find_painting_wall(const FloorPlan& plan, const Exhibit& exhibit) {
  PaintingWall best;
  for (const Room& room : plan.rooms) {
    if (!exhibit.room.empty() && room.id != exhibit.room) continue;
    const std::size_t n = room.polygon.size();
    for (std::size_t k = 0; k < n; ++k) {
      const glm::dvec2 a = room.polygon[k], b = room.polygon[(k + 1) % n];
      const double l = geo::length(b - a);
      if (l <= 0) continue;
      double t = 0;
      const double d = geo::point_segment_distance(exhibit.at, a, b, &t);
      if (d < best.offset) {
        best.offset = d;
        best.u = (b - a) / l;
        best.n = glm::dvec2(-best.u.y, best.u.x);
        best.foot = a + t * (b - a);
      }
    }
  }
  return best;
}

}  // namespace detail

double FloorGrid::cell_size_for(const FloorPlan& plan, int cells) {
  if (cells <= 0) throw Error("fields: cells along the longer side must be > 0");
  glm::dvec2 lo(kInf), hi(-kInf);
  for (const Room& r : plan.rooms)
    for (auto p : r.polygon) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  if (!(hi.x > lo.x) || !(hi.y > lo.y)) throw Error("fields: the floor plan has no extent");
  return std::max(hi.x - lo.x, hi.y - lo.y) / cells;
}

FloorGrid::FloorGrid(const FloorPlan& plan, std::span<const Exhibit> exhibits,
                     const GridOptions& options, std::string source_name)
    : plan_(plan),
      exhibits_(exhibits.begin(), exhibits.end()),
      source_name_(std::move(source_name)) {
  const std::string& src = source_name_;
  if (!std::isfinite(options.cell_size) || options.cell_size <= 0)
    throw Error("fields: cell size must be a finite number of metres > 0, got " +
                fmt(options.cell_size));
  if (!std::isfinite(options.agent_radius) || options.agent_radius < 0)
    throw Error("fields: agent radius must be a finite number of metres >= 0, got " +
                fmt(options.agent_radius));
  if (options.max_cells <= 0) throw Error("fields: max_cells must be > 0");
  h_ = options.cell_size;
  radius_ = options.agent_radius;
  const double T = plan.wall_thickness, r = radius_;
  // A plan that passed validation (every loaded scene) has rooms of 3 or more finite
  // vertices, a positive wall thickness and doors on walls. Plans built in code (tests,
  // benchmarks) reach here unvalidated, so what would crash or rasterize garbage below is still
  // refused: a non-finite vertex fails the cell cap test (its product is then not a number), a
  // non-finite door is on no room edge.
  if (!std::isfinite(T) || T <= 0)
    throw SceneError(src, "/floor_plan/wall_thickness", "wall thickness must be > 0 metres");
  if (plan.rooms.empty()) throw SceneError(src, "/floor_plan/rooms", "the floor plan has no rooms");
  glm::dvec2 lo(kInf), hi(-kInf);
  for (std::size_t k = 0; k < plan.rooms.size(); ++k) {
    const Room& room = plan.rooms[k];
    if (room.polygon.size() < 3)
      throw SceneError(src, "/floor_plan/rooms/" + std::to_string(k) + "/polygon",
                       "room '" + room.id + "' needs at least 3 vertices");
    for (auto p : room.polygon) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  }
  const double margin = T / 2 + r + h_;
  lo -= glm::dvec2(margin);
  hi += glm::dvec2(margin);
  const double fx = std::ceil((hi.x - lo.x) / h_), fy = std::ceil((hi.y - lo.y) / h_);
  if (!(fx * fy <= double(options.max_cells)))
    throw Error("fields: a grid of " + fmt(h_) + " m cells over " + fmt(hi.x - lo.x) + " x " +
                fmt(hi.y - lo.y) + " m needs " + fmt(fx * fy) + " cells, more than the cap of " +
                std::to_string(options.max_cells) + "; use a larger cell size");
  nx_ = int(fx);
  ny_ = int(fy);
  origin_ = lo;

  // Doors and walls come from the plan layout.
  const PlanLayout layout = plan_layout(plan, exhibits_);
  for (std::size_t d = 0; d < plan.doors.size(); ++d) {
    const Door& door = plan.doors[d];
    const DoorOpening& opening = layout.doors[d];
    const std::string path = "/floor_plan/doors/" + std::to_string(d);
    if (opening.edges.empty())
      throw SceneError(src, path + "/at",
                       "door '" + door.id + "' at " + fmt(door.at) + " is not on any room edge");
    // The agent radius is this module's business: validation cannot know it.
    if (!(door.width / 2 - r > 0))
      throw SceneError(src, path + "/width",
                       "door '" + door.id + "' (" + fmt(door.width) +
                           " m) is not wider than twice the agent radius (" + fmt(r) + " m)");
    DoorGap gap;
    gap.id = door.id;
    gap.centre = door.at;
    gap.half_width = door.width / 2 - r;
    gap.half_depth = T / 2 + r;
    gap.along = opening.u;
    gap.inward = opening.inward;
    gap.room = plan.rooms[opening.rooms[0]].id;
    gap.exterior = opening.exterior;
    doors_.push_back(gap);
  }

  // Walls: one box per stretch of room edge between door gaps (the layout's edge walls), shared
  // edges once, grown by the agent radius.
  std::vector<Polygon> bare_walls;  // without agent radius, for the exhibit checks
  for (const EdgeWall& w : layout.edge_walls) {
    if (w.shared_with_earlier_room) continue;
    const glm::dvec2 a = w.a, u = w.u;
    const double tr = std::max(T / 2 + r, 0.5 * h_ * (std::abs(u.x) + std::abs(u.y)) * kRasterPad);
    Obstacle o;
    o.kind = ObstacleKind::Wall;
    o.owner = plan.rooms[std::size_t(w.room)].id;
    const double g0 = w.at_vertex0 ? T / 2 + r : r, g1 = w.at_vertex1 ? T / 2 + r : r;
    o.shape = geo::box(a, u, w.s0 - g0, w.s1 + g1, -(T / 2 + r), T / 2 + r);
    const double q0 = w.at_vertex0 ? tr : r, q1 = w.at_vertex1 ? tr : r;
    o.raster = geo::box(a, u, w.s0 - q0, w.s1 + q1, -tr, tr);
    obstacles_.push_back(std::move(o));
    bare_walls.push_back(geo::box(a, u, w.s0 - (w.at_vertex0 ? T / 2 : 0),
                                  w.s1 + (w.at_vertex1 ? T / 2 : 0), -T / 2, T / 2));
  }

  // Exhibits: pedestals are obstacles; paintings must hang on a wall of their room.
  std::size_t next_pedestal = 0;  // layout.pedestals is in exhibit order
  for (std::size_t k = 0; k < exhibits_.size(); ++k) {
    const Exhibit& ex = exhibits_[k];
    const std::string path = "/exhibits/" + std::to_string(k);
    if (!finite2(ex.at) || !finite2(ex.size) || !std::isfinite(ex.yaw))
      throw SceneError(src, path, "exhibit '" + ex.id + "' has a non-finite position or size");
    const Room* room = nullptr;
    if (!ex.room.empty()) {
      for (const Room& rm : plan.rooms)
        if (rm.id == ex.room) room = &rm;
      if (!room)
        throw SceneError(src, path + "/room",
                         "exhibit '" + ex.id + "' names unknown room '" + ex.room + "'");
    }
    if (ex.kind == ExhibitKind::Pedestal) {
      if (!(ex.size.x > 0) || !(ex.size.y > 0))
        throw SceneError(src, path + "/size", "pedestal '" + ex.id + "' size must be > 0 metres");
      const bool inside = room ? geo::point_in_polygon(ex.at, room->polygon) : inside_rooms(ex.at);
      if (!inside)
        throw SceneError(src, path + "/at",
                         "pedestal '" + ex.id + "' at " + fmt(ex.at) + " is outside its room" +
                             (room ? " '" + room->id + "'" : std::string()));
      const PedestalFootprint& fp = layout.pedestals[next_pedestal++];
      const glm::dvec2 u = fp.u;
      const Polygon& bare = fp.corners;
      for (std::size_t w = 0; w < bare_walls.size(); ++w)
        if (geo::convex_overlap(bare, bare_walls[w], 1e-6))
          throw SceneError(src, path,
                           "pedestal '" + ex.id + "' at " + fmt(ex.at) +
                               " overlaps a wall (an exhibit inside a wall cannot be visited)");
      Obstacle o;
      o.kind = ObstacleKind::Pedestal;
      o.owner = ex.id;
      o.shape = geo::box(ex.at, u, -ex.size.x / 2 - r, ex.size.x / 2 + r, -ex.size.y / 2 - r,
                         ex.size.y / 2 + r);
      o.raster = o.shape;
      obstacles_.push_back(std::move(o));
    } else {
      const PaintingWall w = find_painting_wall(plan, ex);
      if (!(w.offset <= T / 2 + kOnWallTolerance))
        throw SceneError(src, path + "/at",
                         "painting '" + ex.id + "' at " + fmt(ex.at) + " is not on a wall" +
                             (room ? " of room '" + room->id + "'" : std::string()) +
                             " (nearest wall line " + fmt(w.offset) + " m away)");
      if (!(ex.size.x > 0))
        throw SceneError(src, path + "/size", "painting '" + ex.id + "' width must be > 0");
    }
  }

  // Rasterize: rooms (half-open scanline rule), then obstacle boxes (closed).
  const std::size_t N = std::size_t(nx_) * ny_;
  std::vector<std::uint8_t> inside(N, 0);
  obstacle_.assign(N, 0);
  std::vector<double> xs;
  for (int j = 0; j < ny_; ++j) {
    const double y = origin_.y + (j + 0.5) * h_;
    for (const Room& room : plan.rooms) {
      xs.clear();
      const Polygon& poly = room.polygon;
      for (std::size_t k = 0, l = poly.size() - 1; k < poly.size(); l = k++) {
        const glm::dvec2 a = poly[l], b = poly[k];
        if ((a.y <= y) != (b.y <= y)) xs.push_back(a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y));
      }
      std::sort(xs.begin(), xs.end());
      for (std::size_t k = 0; k + 1 < xs.size(); k += 2)
        mark_span(inside, nx_, j, origin_.x, h_, xs[k], xs[k + 1], false);
    }
  }
  for (const Obstacle& o : obstacles_) {
    double ylo = kInf, yhi = -kInf;
    for (auto p : o.raster) {
      ylo = std::min(ylo, p.y);
      yhi = std::max(yhi, p.y);
    }
    const int j0 = std::max(0, int(std::ceil((ylo - origin_.y) / h_ - 0.5)));
    const int j1 = std::min(ny_ - 1, int(std::floor((yhi - origin_.y) / h_ - 0.5)));
    for (int j = j0; j <= j1; ++j) {
      const double y = origin_.y + (j + 0.5) * h_;
      double x0 = kInf, x1 = -kInf;
      for (std::size_t k = 0; k < o.raster.size(); ++k) {
        const glm::dvec2 a = o.raster[k], b = o.raster[(k + 1) % o.raster.size()];
        if (a.y == b.y) {
          if (a.y == y) {
            x0 = std::min({x0, a.x, b.x});
            x1 = std::max({x1, a.x, b.x});
          }
          continue;
        }
        if ((y < std::min(a.y, b.y)) || (y > std::max(a.y, b.y))) continue;
        const double x = a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y);
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
      }
      if (x0 <= x1) mark_span(obstacle_, nx_, j, origin_.x, h_, x0, x1, true);
    }
  }
  free_.assign(N, 0);
  for (std::size_t k = 0; k < N; ++k) free_[k] = inside[k] && !obstacle_[k];

  // Convex corners of the free space among the obstacle vertices.
  for (const Obstacle& o : obstacles_) {
    for (const glm::dvec2 v : o.shape) {
      bool dup = false;
      for (const Corner& c : corners_)
        if (geo::length(c.at - v) < kGeomEps) dup = true;
      if (dup) continue;
      std::vector<double> angles;
      auto add_edges = [&](const Polygon& poly) {
        for (std::size_t k = 0; k < poly.size(); ++k) {
          const glm::dvec2 a = poly[k], b = poly[(k + 1) % poly.size()];
          if (geo::point_segment_distance(v, a, b) > kGeomEps) continue;
          if (geo::length(a - v) > kGeomEps)
            angles.push_back(wrap_angle(det::atan2(a.y - v.y, a.x - v.x)));
          if (geo::length(b - v) > kGeomEps)
            angles.push_back(wrap_angle(det::atan2(b.y - v.y, b.x - v.x)));
        }
      };
      for (const Obstacle& q : obstacles_) add_edges(q.shape);
      for (const Room& rm : plan.rooms) add_edges(rm.polygon);
      std::sort(angles.begin(), angles.end());
      std::vector<double> uniq;
      for (double a : angles)
        if (uniq.empty() || a - uniq.back() > 1e-12) uniq.push_back(a);
      if (uniq.size() >= 2 && uniq.back() - uniq.front() > kTwoPi - 1e-12) uniq.pop_back();
      if (uniq.size() < 2) continue;
      const std::size_t m = uniq.size();
      std::vector<bool> blocked(m);
      for (std::size_t k = 0; k < m; ++k) {
        const double a0 = uniq[k], a1 = k + 1 < m ? uniq[k + 1] : uniq[0] + kTwoPi;
        blocked[k] = blocked_point(v + kProbe * dir(0.5 * (a0 + a1)));
      }
      // Exactly one blocked run, narrower than pi.
      std::size_t runs = 0, start = 0;
      for (std::size_t k = 0; k < m; ++k)
        if (blocked[k] && !blocked[(k + m - 1) % m]) {
          ++runs;
          start = k;
        }
      if (runs != 1) continue;
      double width = 0;
      std::size_t k = start;
      while (blocked[k]) {
        const double a0 = uniq[k], a1 = k + 1 < m ? uniq[k + 1] : uniq[0] + kTwoPi;
        width += a1 - a0;
        k = (k + 1) % m;
      }
      if (!(width < kPi - 1e-9)) continue;
      corners_.push_back({v, uniq[start], uniq[start] + width});
    }
  }
}

std::optional<glm::ivec2> FloorGrid::cell_at(glm::dvec2 p) const {
  const double fx = std::floor((p.x - origin_.x) / h_), fy = std::floor((p.y - origin_.y) / h_);
  if (!(fx >= 0 && fy >= 0 && fx < nx_ && fy < ny_)) return std::nullopt;
  return glm::ivec2(int(fx), int(fy));
}

bool FloorGrid::is_free_point(glm::dvec2 p) const {
  const auto c = cell_at(p);
  return c && is_free(c->x, c->y);
}

bool FloorGrid::inside_rooms(glm::dvec2 p) const {
  for (const Room& r : plan_.rooms)
    if (geo::point_in_polygon(p, r.polygon)) return true;
  return false;
}

bool FloorGrid::blocked_point(glm::dvec2 p) const {
  if (!inside_rooms(p)) return true;
  for (const Obstacle& o : obstacles_)
    if (geo::inside_convex_grown(p, o.shape, -kGeomEps)) return true;
  return false;
}

bool FloorGrid::grid_clear(glm::dvec2 a, glm::dvec2 b, double allowance_a,
                           double allowance_b) const {
  const double L = geo::length(b - a);
  const auto ca = cell_at(a), cb = cell_at(b);
  if (!ca || !cb) return false;
  if (L <= 0) return true;
  const glm::dvec2 d = (b - a) / L;
  // Blocked cells count only away from both ends: an end on an obstacle corner lies inside the
  // rasterized obstacle, and a line grazing a slanted edge toward its corner crosses its
  // staircase for about a cell.
  bool clear = true, reached = false;
  traverse(*this, a, d, L, [&](int i, int j, double t0, double t1) {
    if (t1 >= L) reached = true;
    if (!is_free(i, j) && t0 >= allowance_a && t1 <= L - allowance_b) {
      clear = false;
      return false;
    }
    return true;
  });
  return clear && reached;
}

}  // namespace synmov::fields
