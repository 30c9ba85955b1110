// 2-D obstacles (walls, pedestals) and the swept-disc clip that keeps every agent out of them.
#include <algorithm>
#include <cmath>
#include <limits>

#include "synmov/base/error.h"
#include "synmov/base/geometry2d.h"
#include "synmov/scene/obstacle_map.h"
#include "synmov/scene/plan_layout.h"

namespace synmov {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Bisection steps of the clip's fallback: 2^-48 of a step's length, far below wall_epsilon.
constexpr int kClipBisections = 48;
// The exact clip fraction is backed off by this much before it is checked, m (far below
// wall_epsilon, far above the rounding of the distances).
constexpr double kClipBackOff = 1e-9;
// Point clearance must exceed target + move length by this much to accept a move without the
// segment test (rounding of the point distance), m.
constexpr double kClearanceMargin = 1e-9;
// An obstacle within the clip distance plus this touches the end of a clipped move, m.
constexpr double kTouchTolerance = 1e-6;
// Contact normals agreeing this well are one contact direction, 1.
constexpr double kSameNormalCos = 0.999;
// Wall pieces between door openings at most this long are dropped (a sliver between two
// openings or an opening and an edge end), metres.
constexpr double kMinWallPiece = 1e-6;

}  // namespace

void ObstacleMap::add_polygon(std::vector<glm::dvec2> poly, std::string name) {
  if (poly.size() < 3) throw Error("obstacles: obstacle '" + name + "' has fewer than 3 vertices");
  for (const auto& p : poly)
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      throw Error("obstacles: obstacle '" + name + "' has a non-finite vertex");
  const double area = geo::signed_area(poly);
  if (!(std::abs(area) > 0)) throw Error("obstacles: obstacle '" + name + "' has zero area");
  if (area < 0) std::reverse(poly.begin(), poly.end());
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    const auto& c = poly[(i + 2) % poly.size()];
    if (geo::orient(a, b, c) < 0)
      throw Error("obstacles: obstacle '" + name + "' is not convex at vertex " +
                  std::to_string((i + 1) % poly.size()));
  }
  obstacles_.push_back({std::move(poly), std::move(name)});
}

void ObstacleMap::add_wall(glm::dvec2 a, glm::dvec2 b, double thickness, std::string name,
                           bool extend_ends) {
  const glm::dvec2 d = b - a;
  const double len = std::sqrt(d.x * d.x + d.y * d.y);
  if (!(len > 0) || !(thickness > 0))
    throw Error("obstacles: wall '" + name + "' has zero length or thickness");
  const glm::dvec2 u = d / len;
  const glm::dvec2 n(-u.y, u.x);
  const double h = 0.5 * thickness;
  const glm::dvec2 a2 = extend_ends ? a - u * h : a;
  const glm::dvec2 b2 = extend_ends ? b + u * h : b;
  add_polygon({a2 - n * h, b2 - n * h, b2 + n * h, a2 + n * h}, std::move(name));
}

ObstacleMap ObstacleMap::from_scene(const Scene& scene) {
  ObstacleMap m;
  const double t = scene.plan.wall_thickness;
  const PlanLayout layout = plan_layout(scene);
  // Every room's edge walls (a wall two rooms share is two coincident rectangles), each
  // lengthened by t/2 where it ends at a vertex. Slivers between door jambs are no obstacle.
  int last_room = -1;
  std::size_t last_edge = 0;
  int piece = 0;
  for (const EdgeWall& w : layout.edge_walls) {
    if (w.room != last_room || w.edge != last_edge) piece = 0;
    last_room = w.room, last_edge = w.edge;
    if (w.s1 - w.s0 <= kMinWallPiece && !(w.at_vertex0 || w.at_vertex1)) continue;
    glm::dvec2 p0 = w.a + w.u * w.s0, p1 = w.a + w.u * w.s1;
    if (w.at_vertex0) p0 -= w.u * (0.5 * t);
    if (w.at_vertex1) p1 += w.u * (0.5 * t);
    m.add_wall(p0, p1, t,
               "wall " + scene.plan.rooms[std::size_t(w.room)].id + " edge " +
                   std::to_string(w.edge) + " piece " + std::to_string(piece++),
               false);
  }
  for (const PedestalFootprint& f : layout.pedestals)
    m.add_polygon(f.corners, "pedestal " + scene.exhibits[std::size_t(f.exhibit)].id);
  m.finalize();
  return m;
}

void ObstacleMap::finalize(double cell_size) {
  cell_ = cell_size;
  box_lo_.clear();
  box_hi_.clear();
  glm::dvec2 lo(kInf), hi(-kInf);
  for (const auto& o : obstacles_) {
    glm::dvec2 l(kInf), h(-kInf);
    for (const auto& p : o.polygon) {
      l = glm::min(l, p);
      h = glm::max(h, p);
    }
    box_lo_.push_back(l);
    box_hi_.push_back(h);
    lo = glm::min(lo, l);
    hi = glm::max(hi, h);
  }
  cell_start_.clear();
  cell_items_.clear();
  if (obstacles_.empty()) {
    nx_ = ny_ = 0;
    return;
  }
  // Bound the grid to 2^22 cells by growing the cell if the plan is huge.
  while ((hi.x - lo.x) / cell_ * (hi.y - lo.y) / cell_ > 4194304.0) cell_ *= 2;
  grid_lo_ = lo;
  nx_ = int(std::floor((hi.x - lo.x) / cell_)) + 1;
  ny_ = int(std::floor((hi.y - lo.y) / cell_)) + 1;
  std::vector<int> count(std::size_t(nx_) * ny_ + 1, 0);
  auto cells = [&](std::size_t i, auto&& fn) {
    const int x0 = std::clamp(int(std::floor((box_lo_[i].x - lo.x) / cell_)), 0, nx_ - 1);
    const int x1 = std::clamp(int(std::floor((box_hi_[i].x - lo.x) / cell_)), 0, nx_ - 1);
    const int y0 = std::clamp(int(std::floor((box_lo_[i].y - lo.y) / cell_)), 0, ny_ - 1);
    const int y1 = std::clamp(int(std::floor((box_hi_[i].y - lo.y) / cell_)), 0, ny_ - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) fn(std::size_t(y) * nx_ + x);
  };
  for (std::size_t i = 0; i < obstacles_.size(); ++i)
    cells(i, [&](std::size_t c) { ++count[c + 1]; });
  for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
  cell_start_ = count;
  cell_items_.assign(std::size_t(count.back()), 0);
  std::vector<int> fill(count.begin(), count.end() - 1);
  // Items within a cell in increasing obstacle index: deterministic order.
  for (std::size_t i = 0; i < obstacles_.size(); ++i)
    cells(i, [&](std::size_t c) { cell_items_[std::size_t(fill[c]++)] = int(i); });
}

void ObstacleMap::query(glm::dvec2 lo, glm::dvec2 hi, std::vector<int>& out) const {
  out.clear();
  if (nx_ == 0) return;
  const int x0 = int(std::floor((lo.x - grid_lo_.x) / cell_));
  const int x1 = int(std::floor((hi.x - grid_lo_.x) / cell_));
  const int y0 = int(std::floor((lo.y - grid_lo_.y) / cell_));
  const int y1 = int(std::floor((hi.y - grid_lo_.y) / cell_));
  if (x1 < 0 || y1 < 0 || x0 >= nx_ || y0 >= ny_) return;
  for (int y = std::max(y0, 0); y <= std::min(y1, ny_ - 1); ++y)
    for (int x = std::max(x0, 0); x <= std::min(x1, nx_ - 1); ++x) {
      const std::size_t c = std::size_t(y) * nx_ + x;
      for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const int i = cell_items_[std::size_t(k)];
        if (box_lo_[i].x <= hi.x && box_hi_[i].x >= lo.x && box_lo_[i].y <= hi.y &&
            box_hi_[i].y >= lo.y)
          out.push_back(i);
      }
    }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

bool ObstacleMap::any_near(glm::dvec2 p, double range) const {
  if (nx_ == 0) return false;
  const int x0 = int(std::floor((p.x - range - grid_lo_.x) / cell_));
  const int x1 = int(std::floor((p.x + range - grid_lo_.x) / cell_));
  const int y0 = int(std::floor((p.y - range - grid_lo_.y) / cell_));
  const int y1 = int(std::floor((p.y + range - grid_lo_.y) / cell_));
  if (x1 < 0 || y1 < 0 || x0 >= nx_ || y0 >= ny_) return false;
  for (int y = std::max(y0, 0); y <= std::min(y1, ny_ - 1); ++y)
    for (int x = std::max(x0, 0); x <= std::min(x1, nx_ - 1); ++x) {
      const std::size_t c = std::size_t(y) * nx_ + x;
      for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const int i = cell_items_[std::size_t(k)];
        if (box_lo_[i].x <= p.x + range && box_hi_[i].x >= p.x - range &&
            box_lo_[i].y <= p.y + range && box_hi_[i].y >= p.y - range)
          return true;
      }
    }
  return false;
}

double ObstacleMap::clearance(glm::dvec2 p, double range, int* which) const {
  std::vector<int> cand;
  query(p - glm::dvec2(range), p + glm::dvec2(range), cand);
  double best = kInf;
  for (int i : cand) {
    const double d = geo::point_convex_distance(p, obstacles_[i].polygon);
    if (d < best) {
      best = d;
      if (which) *which = i;
    }
  }
  return best;
}

double ObstacleMap::segment_clearance(glm::dvec2 a, glm::dvec2 b, double range) const {
  std::vector<int> cand;
  query(glm::min(a, b) - glm::dvec2(range), glm::max(a, b) + glm::dvec2(range), cand);
  double best = kInf;
  for (int i : cand)
    best = std::min(best, geo::segment_convex_distance(a, b, obstacles_[i].polygon));
  return best;
}

namespace {

// Minimum distance from segment a-b to the candidate obstacles.
double seg_min(const ObstacleMap& m, const std::vector<int>& cand, glm::dvec2 a, glm::dvec2 b) {
  double best = kInf;
  for (int i : cand)
    best = std::min(best, geo::segment_convex_distance(a, b, m.obstacles()[i].polygon));
  return best;
}

// First t in [0, 1] at which p0 + t d comes closer than `target` to the convex polygon (CCW),
// or +inf if it never does on [0, 1]: the ray's entry into the polygon grown by a disc of
// radius target, whose outer boundary is the edges offset outwards plus arcs at the vertices.
double entry_time(const std::vector<glm::dvec2>& poly, glm::dvec2 p0, glm::dvec2 d, double target) {
  double t_in = kInf;
  const double dd = geo::dot(d, d);
  if (!(dd > 0)) return kInf;
  const std::size_t n = poly.size();
  for (std::size_t k = 0; k < n; ++k) {
    const glm::dvec2 a = poly[k], b = poly[(k + 1) % n];
    const glm::dvec2 e = b - a;
    const double len = geo::length(e);
    if (!(len > 0)) continue;
    const glm::dvec2 u = e / len, out(u.y, -u.x);  // outward normal of a CCW polygon
    // Offset edge: h(t) = (p0 + t d - a) . out falls to target while the foot is on the edge.
    const double h0 = geo::dot(p0 - a, out), hd = geo::dot(d, out);
    if (h0 >= target && hd < 0) {
      const double t = (target - h0) / hd;
      const double w = geo::dot(p0 + d * t - a, u);
      if (t >= 0 && w >= 0 && w <= len) t_in = std::min(t_in, t);
    }
    // Vertex arc: |p0 + t d - a| = target, the smaller root.
    const glm::dvec2 q = p0 - a;
    const double bq = geo::dot(d, q), cq = geo::dot(q, q) - target * target;
    const double disc = bq * bq - dd * cq;
    if (cq >= 0 && bq < 0 && disc >= 0) {
      const double t = (-bq - std::sqrt(disc)) / dd;
      if (t >= 0) t_in = std::min(t_in, t);
    }
  }
  return t_in <= 1 ? t_in : kInf;
}

// One straight clipped move: the largest fraction s of p0->p1 whose swept segment keeps
// distance >= target from the candidates (monotone in s: a longer segment is never farther).
// `clearance` is the start's distance to the candidates (>= target). The exact entry time into
// the grown obstacles gives s; it is backed off by kClipBackOff and checked with the segment
// distance, and bisection (kClipBisections halvings) takes over should rounding fail the check,
// so the result always passes it.
glm::dvec2 clip_straight(const ObstacleMap& m, const std::vector<int>& cand, glm::dvec2 p0,
                         glm::dvec2 p1, double target, double clearance, bool& clipped) {
  clipped = false;
  const glm::dvec2 d = p1 - p0;
  const double len = geo::length(d);
  // The whole segment lies within len of its start: clear by the triangle inequality.
  if (clearance - len >= target + kClearanceMargin) return p1;
  double t = kInf;
  for (int i : cand) t = std::min(t, entry_time(m.obstacles()[i].polygon, p0, d, target));
  if (t == kInf && seg_min(m, cand, p0, p1) >= target) return p1;
  clipped = true;
  if (t != kInf && len > 0) {
    const double s = std::max(0.0, t - kClipBackOff / len);
    const glm::dvec2 pc = s == 0 ? p0 : p0 + d * s;
    if (s == 0 || seg_min(m, cand, p0, pc) >= target) return pc;
  }
  double lo = 0, hi = 1;
  for (int k = 0; k < kClipBisections; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (seg_min(m, cand, p0, p0 + d * mid) >= target)
      lo = mid;
    else
      hi = mid;
  }
  return lo == 0 ? p0 : p0 + d * lo;
}

// Unit normal out of the nearest candidate obstacle at p (towards p).
glm::dvec2 contact_normal(const ObstacleMap& m, const std::vector<int>& cand, glm::dvec2 p,
                          glm::dvec2 fallback) {
  double best = kInf;
  glm::dvec2 q = p;
  for (int i : cand) {
    const glm::dvec2 c = geo::closest_point_convex(p, m.obstacles()[i].polygon);
    const glm::dvec2 e = p - c;
    const double d = std::sqrt(e.x * e.x + e.y * e.y);
    if (d < best) {
      best = d;
      q = c;
    }
  }
  const glm::dvec2 e = p - q;
  const double len = std::sqrt(e.x * e.x + e.y * e.y);
  if (len > 0) return e / len;
  const double fl = std::sqrt(fallback.x * fallback.x + fallback.y * fallback.y);
  return fl > 0 ? fallback / fl : glm::dvec2(1, 0);
}

}  // namespace

ObstacleMap::Clip ObstacleMap::clip_move(glm::dvec2 p0, glm::dvec2 p1, double r,
                                         double epsilon) const {
  Clip out{p1, glm::dvec2(0.0), glm::dvec2(0.0), false};
  const double reach = r + epsilon;
  // The slide stays within |p1 - p0| of the segment, so this box holds every obstacle either
  // part of the move can reach.
  const glm::dvec2 d = p1 - p0;
  const double pad = reach + std::sqrt(d.x * d.x + d.y * d.y);
  // Per-thread candidate buffer: clip_move runs for every agent every substep.
  thread_local std::vector<int> cand;
  query(glm::min(p0, p1) - glm::dvec2(pad), glm::max(p0, p1) + glm::dvec2(pad), cand);
  if (cand.empty()) return out;
  double c0 = kInf;
  for (int i : cand) c0 = std::min(c0, geo::point_convex_distance(p0, obstacles_[i].polygon));
  // Never ask for more clearance than the start has: the start is always acceptable.
  const double target = std::min(reach, c0);
  bool clipped = false;
  const glm::dvec2 pc = clip_straight(*this, cand, p0, p1, target, c0, clipped);
  if (!clipped) return out;
  out.contact = true;
  out.normal = contact_normal(*this, cand, pc, p0 - p1);
  // Slide: the rest of the move without its component into the obstacle.
  glm::dvec2 rest = p1 - pc;
  const double into = rest.x * out.normal.x + rest.y * out.normal.y;
  if (into < 0) rest -= out.normal * into;
  double cs = kInf;
  for (int i : cand) cs = std::min(cs, geo::point_convex_distance(pc, obstacles_[i].polygon));
  bool clipped2 = false;
  const glm::dvec2 slid =
      clip_straight(*this, cand, pc, pc + rest, std::min(reach, cs), cs, clipped2);
  // What the step reports is the straight segment p0 -> end; keep the slide only when that
  // segment is clear too (around a door jamb the bent path can be clear while the chord is not).
  out.position = seg_min(*this, cand, p0, slid) >= target ? slid : pc;
  // The obstacles the end touches (within kTouchTolerance of the clip distance), nearest first:
  // the first two facing different ways give the normals.
  double best[2] = {kInf, kInf};
  glm::dvec2 found[2] = {glm::dvec2(0.0), glm::dvec2(0.0)};
  for (int i : cand) {
    const glm::dvec2 c = geo::closest_point_convex(out.position, obstacles_[i].polygon);
    const glm::dvec2 e = out.position - c;
    const double dist = geo::length(e);
    if (!(dist > 0) || dist > target + kTouchTolerance) continue;
    const glm::dvec2 nrm = e / dist;
    if (dist < best[0]) {
      if (geo::dot(found[0], nrm) < kSameNormalCos) best[1] = best[0], found[1] = found[0];
      best[0] = dist, found[0] = nrm;
    } else if (dist < best[1] && geo::dot(found[0], nrm) < kSameNormalCos) {
      best[1] = dist, found[1] = nrm;
    }
  }
  if (best[0] < kInf) out.normal = found[0];
  if (best[1] < kInf) out.normal2 = found[1];
  return out;
}

bool ObstacleMap::chord_clear(glm::dvec2 a, glm::dvec2 b, double r, double epsilon) const {
  const double reach = r + epsilon;
  thread_local std::vector<int> cand;
  query(glm::min(a, b) - glm::dvec2(reach), glm::max(a, b) + glm::dvec2(reach), cand);
  if (cand.empty()) return true;
  double c0 = kInf;
  for (int i : cand) c0 = std::min(c0, geo::point_convex_distance(a, obstacles_[i].polygon));
  return seg_min(*this, cand, a, b) >= std::min(reach, c0);
}

}  // namespace synmov
