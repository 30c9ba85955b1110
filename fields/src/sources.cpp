// Field sources: exhibits and doors as convex polygons with emitting edges, and the seed cells
// next to them that every method starts from.
#include <cmath>
#include <string>

#include "field_detail.h"
#include "geometry.h"
#include "grid_detail.h"
#include "synmov/fields.h"

namespace synmov::fields {

using namespace detail;

double FieldSource::distance(glm::dvec2 p, glm::dvec2* closest) const {
  const std::size_t n = shape.size();
  if (geo::inside_convex_grown(p, shape, 0.0)) {
    if (closest) *closest = p;
    return 0.0;
  }
  double best = kInf;
  for (std::size_t k = 0; k < n; ++k) {
    if (!emits[k]) continue;
    const glm::dvec2 a = shape[k], b = shape[(k + 1) % n];
    const glm::dvec2 e = b - a;
    const double l = geo::length(e);
    if (l <= 0) continue;
    const glm::dvec2 out(e.y / l, -e.x / l);  // outward normal of a CCW polygon
    if (geo::dot(p - a, out) < -kGeomEps) continue;
    double t = 0;
    const double d = geo::point_segment_distance(p, a, b, &t);
    if (d < best) {
      best = d;
      if (closest) *closest = a + t * e;
    }
  }
  return best;
}

namespace detail {

std::vector<Seed> source_seeds(const FloorGrid& g, const FieldSource& src) {
  const double h = g.cell_size();
  const double radius = kSeedRadiusCells * h;
  glm::dvec2 lo(kInf), hi(-kInf);
  for (auto p : src.shape) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  lo -= glm::dvec2(radius + h);
  hi += glm::dvec2(radius + h);
  const int i0 = std::max(0, int(std::floor((lo.x - g.origin().x) / h)));
  const int j0 = std::max(0, int(std::floor((lo.y - g.origin().y) / h)));
  const int i1 = std::min(g.nx() - 1, int(std::floor((hi.x - g.origin().x) / h)));
  const int j1 = std::min(g.ny() - 1, int(std::floor((hi.y - g.origin().y) / h)));
  std::vector<Seed> seeds;
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      if (!g.is_free(i, j)) continue;
      const glm::dvec2 c = g.cell_centre(i, j);
      glm::dvec2 q;
      const double d = src.distance(c, &q);
      if (!(d <= radius)) continue;
      if (d > 0 && !g.grid_clear(q, c, kLaunchCells * h)) continue;
      seeds.push_back({g.index(i, j), d});
    }
  return seeds;
}

}  // namespace detail

namespace {

glm::dvec2 nearest_seed(const FloorGrid& g, const std::vector<Seed>& seeds, glm::dvec2 p) {
  double best = kInf;
  glm::dvec2 at = p;
  for (const Seed& s : seeds) {
    const glm::dvec2 c = g.cell_centre(s.index % g.nx(), s.index / g.nx());
    const double d = geo::length(c - p);
    if (d < best) {
      best = d;
      at = c;
    }
  }
  return at;
}

}  // namespace

FieldSource exhibit_source(const FloorGrid& g, std::size_t index) {
  SYNMOV_INVARIANT(index < g.exhibits().size(), "exhibit_index_in_range");
  const Exhibit& ex = g.exhibits()[index];
  const double T = g.plan().wall_thickness, r = g.agent_radius();
  FieldSource src;
  src.id = ex.id;
  glm::dvec2 prefer = ex.at;
  if (ex.kind == ExhibitKind::Pedestal) {
    const PedestalFootprint f = pedestal_footprint(ex);
    src.shape = geo::box(f.centre, f.u, -f.half.x - r, f.half.x + r, -f.half.y - r, f.half.y + r);
    src.emits.assign(4, true);
  } else {
    const PaintingWall w = find_painting_wall(g.plan(), ex);
    SYNMOV_INVARIANT(std::isfinite(w.offset), "painting_has_wall");
    // The wall slab behind the painting, from the wall line to the face; only the face emits.
    src.shape = geo::box(w.foot, w.u, -ex.size.x / 2, ex.size.x / 2, 0.0, T / 2 + r);
    src.emits = {false, false, true, false};
    prefer = w.foot + w.n * (T / 2 + r + g.cell_size());
  }
  const std::vector<Seed> seeds = source_seeds(g, src);
  if (seeds.empty())
    throw SceneError(g.source_name(), "/exhibits/" + std::to_string(index),
                     "exhibit '" + ex.id +
                         "' has no free floor cell next to it (is it inside a wall or boxed in "
                         "by other exhibits?)");
  src.stand = nearest_seed(g, seeds, prefer);
  return src;
}

FieldSource door_source(const FloorGrid& g, std::size_t index) {
  SYNMOV_INVARIANT(index < g.doors().size(), "door_index_in_range");
  const DoorGap& d = g.doors()[index];
  FieldSource src;
  src.id = d.id;
  src.shape = geo::box(d.centre, d.along, -d.half_width, d.half_width, -d.half_depth, d.half_depth);
  src.emits = {true, false, true, false};
  const std::vector<Seed> seeds = source_seeds(g, src);
  if (seeds.empty())
    throw SceneError(g.source_name(), "/plan/doors/" + std::to_string(index),
                     "door '" + d.id + "' has no free floor cell next to it");
  src.stand = nearest_seed(g, seeds, d.centre + d.inward * (d.half_depth + g.cell_size()));
  return src;
}

}  // namespace synmov::fields
