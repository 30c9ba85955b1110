// Exact reference: Euclidean shortest paths in the polygonal free space by Dijkstra over the
// visibility graph of the convex corners (exact for polygonal obstacles: a shortest path is a
// polyline that bends only at convex obstacle vertices and ends perpendicular to a source edge
// or at a source vertex).
#include <algorithm>
#include <cmath>
#include <numeric>

#include "geometry.h"
#include "synmov/fields.h"

namespace synmov::fields {

using namespace detail;

namespace {
/// Obstacles are shrunk by this (metres) for line-of-sight tests so that paths may touch them.
constexpr double kTouchEps = 1e-9;
}  // namespace

ExactReference::ExactReference(const FloorGrid& grid, const FieldSource& source)
    : grid_(&grid), source_(source) {
  for (const DoorGap& d : grid.doors()) {
    if (!d.exterior) continue;
    const double w = d.half_width + grid.agent_radius();
    door_segments_.push_back({d.centre - d.along * w, d.centre + d.along * w});
  }
  for (const Obstacle& o : grid.obstacles()) {
    std::array<double, 4> b{kInf, kInf, -kInf, -kInf};
    for (auto p : o.shape) {
      b[0] = std::min(b[0], p.x);
      b[1] = std::min(b[1], p.y);
      b[2] = std::max(b[2], p.x);
      b[3] = std::max(b[3], p.y);
    }
    boxes_.push_back(b);
  }
  const std::size_t n = source.shape.size();
  for (const Corner& c : grid.corners()) {
    bool on_source = false;
    for (std::size_t k = 0; k < n; ++k)
      if (geo::point_segment_distance(c.at, source.shape[k], source.shape[(k + 1) % n]) < 1e-7)
        on_source = true;
    if (!on_source) vertices_.push_back(c.at);
  }
  const std::size_t V = vertices_.size();
  dist_.assign(V, kInf);
  for (std::size_t k = 0; k < V; ++k) dist_[k] = direct(vertices_[k]);
  std::vector<bool> done(V, false);
  for (;;) {
    std::size_t best = V;
    for (std::size_t k = 0; k < V; ++k)
      if (!done[k] && std::isfinite(dist_[k]) && (best == V || dist_[k] < dist_[best])) best = k;
    if (best == V) break;
    done[best] = true;
    for (std::size_t k = 0; k < V; ++k) {
      if (done[k]) continue;
      const double v = dist_[best] + geo::length(vertices_[k] - vertices_[best]);
      if (v < dist_[k] && clear(vertices_[best], vertices_[k])) dist_[k] = v;
    }
  }
}

bool ExactReference::clear(glm::dvec2 a, glm::dvec2 b) const {
  for (const auto& s : door_segments_)
    if (geo::segments_cross(a, b, s[0], s[1])) return false;
  const double x0 = std::min(a.x, b.x), x1 = std::max(a.x, b.x);
  const double y0 = std::min(a.y, b.y), y1 = std::max(a.y, b.y);
  const auto& obs = grid_->obstacles();
  for (std::size_t k = 0; k < obs.size(); ++k) {
    const auto& bb = boxes_[k];
    if (bb[0] > x1 || bb[2] < x0 || bb[1] > y1 || bb[3] < y0) continue;
    if (geo::segment_hits_convex(obs[k].shape, a, b, kTouchEps)) return false;
  }
  return true;
}

double ExactReference::direct(glm::dvec2 p) const {
  const Polygon& s = source_.shape;
  const std::size_t n = s.size();
  if (geo::inside_convex_grown(p, s, 0.0)) return 0.0;
  double best = kInf;
  for (std::size_t k = 0; k < n; ++k) {
    if (!source_.emits[k]) continue;
    const glm::dvec2 a = s[k], b = s[(k + 1) % n];
    const glm::dvec2 e = b - a;
    const double l = geo::length(e);
    if (l <= 0) continue;
    const glm::dvec2 out(e.y / l, -e.x / l);
    if (geo::dot(p - a, out) < -kGeomEps) continue;
    double t = 0;
    const double d = geo::point_segment_distance(p, a, b, &t);
    if (d < best && clear(p, a + t * e)) best = d;
  }
  return best;
}

double ExactReference::distance(glm::dvec2 p) const {
  if (grid_->blocked_point(p)) return kInf;
  double best = direct(p);
  const std::size_t V = vertices_.size();
  std::vector<std::pair<double, std::size_t>> cand;
  cand.reserve(V);
  for (std::size_t k = 0; k < V; ++k)
    if (std::isfinite(dist_[k])) cand.push_back({dist_[k] + geo::length(p - vertices_[k]), k});
  std::sort(cand.begin(), cand.end());
  for (const auto& [v, k] : cand) {
    if (v >= best) break;
    if (clear(vertices_[k], p)) {
      best = v;
      break;
    }
  }
  return best;
}

}  // namespace synmov::fields
