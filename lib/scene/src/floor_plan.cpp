// The floor-plan layout (synmov/scene/plan_layout.h): room-outline predicates, ear clipping,
// shared wall pieces, door openings and pedestal footprints.
#include "synmov/scene/plan_layout.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>

#include "synmov/base/detmath.h"
#include "synmov/base/geometry2d.h"

namespace synmov {

using geo::along;
using geo::cross;
using geo::left_of;
using geo::orient;
using geo::point_segment_distance;
using geo::segments_intersect;
using geo::signed_area;

namespace {

// Smallest room area accepted, square metres: below it the outline is treated as degenerate.
constexpr double kMinRoomArea = 1e-4;

// Two pieces meeting at a vertex count as one straight wall when the sine of the angle between
// them is below this (dimensionless); then neither box is extended past the vertex.
constexpr double kCollinearSine = 1e-9;

bool lex_less(const glm::dvec2& p, const glm::dvec2& q) {
  return p.x < q.x || (p.x == q.x && p.y < q.y);
}

}  // namespace

std::string polygon_problem(const std::vector<glm::dvec2>& poly, std::size_t& where) {
  const std::size_t n = poly.size();
  where = std::size_t(-1);  // the whole outline unless a vertex is named below
  if (n < 3) return "room outline has " + std::to_string(n) + " vertices; at least 3 are needed";
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(poly[i].x) || !std::isfinite(poly[i].y)) {
      where = i;
      return "vertex " + std::to_string(i) + " is not finite";
    }
  for (std::size_t i = 0; i < n; ++i)
    if (poly[i] == poly[(i + 1) % n]) {
      where = (i + 1) % n;
      return "vertices " + std::to_string(i) + " and " + std::to_string((i + 1) % n) +
             " coincide (zero-length edge)";
    }
  if (!(std::fabs(signed_area(poly)) >= kMinRoomArea))
    return "room outline has zero area (|area| < 1e-4 m^2)";
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec2 &a = poly[i], &b = poly[(i + 1) % n], &c = poly[(i + 2) % n];
    // Adjacent edges a-b and b-c overlap only when they are collinear and turn back.
    if (orient(a, b, c) == 0.0 && glm::dot(b - a, c - b) < 0.0) {
      where = (i + 1) % n;
      return "self-intersecting outline: edges " + std::to_string(i) + " and " +
             std::to_string((i + 1) % n) + " fold back onto each other";
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec2 &a = poly[i], &b = poly[(i + 1) % n];
    const glm::dvec2 lo = glm::min(a, b), hi = glm::max(a, b);
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through vertex 0
      const glm::dvec2 &c = poly[j], &d = poly[(j + 1) % n];
      if (std::max(c.x, d.x) < lo.x || std::min(c.x, d.x) > hi.x || std::max(c.y, d.y) < lo.y ||
          std::min(c.y, d.y) > hi.y)
        continue;
      if (segments_intersect(a, b, c, d)) {
        where = j;
        return "self-intersecting outline: edges " + std::to_string(i) + " and " +
               std::to_string(j) + " intersect";
      }
    }
  }
  return {};
}

std::vector<std::array<std::uint32_t, 3>> triangulate(const std::vector<glm::dvec2>& poly) {
  std::vector<std::array<std::uint32_t, 3>> out;
  if (poly.size() < 3) return out;
  std::vector<std::uint32_t> ring(poly.size());
  std::iota(ring.begin(), ring.end(), 0u);
  out.reserve(poly.size() - 2);
  auto is_ear = [&](std::size_t m, std::size_t i) {
    const std::uint32_t ip = ring[(i + m - 1) % m], ic = ring[i], in = ring[(i + 1) % m];
    const glm::dvec2 &a = poly[ip], &b = poly[ic], &c = poly[in];
    if (!(orient(a, b, c) > 0.0)) return false;
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t r = ring[k];
      if (r == ip || r == ic || r == in) continue;
      const glm::dvec2& p = poly[r];
      // Closed test: a vertex on the diagonal a-c also blocks the ear (it would leave a
      // T-junction or a zero-area sliver).
      if (orient(a, b, p) >= 0.0 && orient(b, c, p) >= 0.0 && orient(c, a, p) >= 0.0) return false;
    }
    return true;
  };
  std::size_t cursor = 0;
  while (ring.size() > 3) {
    const std::size_t m = ring.size();
    bool progressed = false;
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t i = (cursor + k) % m;
      if (!is_ear(m, i)) continue;
      out.push_back({ring[(i + m - 1) % m], ring[i], ring[(i + 1) % m]});
      ring.erase(ring.begin() + std::ptrdiff_t(i));
      cursor = i % ring.size();
      progressed = true;
      break;
    }
    if (progressed) continue;
    // No ear: drop a collinear vertex (it bounds no area), else clip the most convex corner
    // (only reachable through rounding on nearly degenerate input). Either way the ring
    // shrinks, so the loop ends.
    std::size_t best = 0;
    double best_o = -INFINITY;
    bool dropped = false;
    for (std::size_t i = 0; i < m; ++i) {
      const double o = orient(poly[ring[(i + m - 1) % m]], poly[ring[i]], poly[ring[(i + 1) % m]]);
      if (o == 0.0) {
        ring.erase(ring.begin() + std::ptrdiff_t(i));
        dropped = true;
        break;
      }
      if (o > best_o) best_o = o, best = i;
    }
    if (dropped) {
      cursor = 0;
      continue;
    }
    if (best_o > 0.0) out.push_back({ring[(best + m - 1) % m], ring[best], ring[(best + 1) % m]});
    ring.erase(ring.begin() + std::ptrdiff_t(best));
    cursor = 0;
  }
  if (ring.size() == 3 && orient(poly[ring[0]], poly[ring[1]], poly[ring[2]]) > 0.0)
    out.push_back({ring[0], ring[1], ring[2]});
  return out;
}

namespace {

// Parameter s where the line q + d s meets the line p + c r (lines not parallel).
double meet(const glm::dvec2& q, const glm::dvec2& d, const glm::dvec2& p, const glm::dvec2& c) {
  return cross(p - q, c) / cross(d, c);
}

// Wall corners sharper than this (angle between the two pieces) get a pillar, not a mitre
// whose tip would reach 1.3 wall thicknesses out: cos(45 degrees).
constexpr double kMitreMaxCos = 0.7071067811865476;
// A wall meeting a straight wall at less than 30 degrees gets a pillar instead of a long
// slanted cut: sin(30 degrees).
constexpr double kStemMinSine = 0.5;

}  // namespace

PedestalFootprint pedestal_footprint(const Exhibit& e) {
  PedestalFootprint f;
  f.centre = e.at;
  f.u = glm::dvec2(det::cos(e.yaw), det::sin(e.yaw));
  f.half = 0.5 * e.size;
  f.corners = geo::box(e.at, f.u, -f.half.x, f.half.x, -f.half.y, f.half.y);
  return f;
}

std::vector<glm::dvec2> pillar_polygon(const glm::dvec2& centre, double t) {
  // Vertices at k * 45 degrees: no face is parallel to an axis-aligned wall, so the pillar
  // never shares a plane with one. Circumradius r = (t/2) / cos(22.5 degrees).
  const double r = 0.5 * t / 0.9238795325112867;
  static constexpr double kUnit[8][2] = {{1, 0},  {0.7071067811865476, 0.7071067811865476},
                                         {0, 1},  {-0.7071067811865476, 0.7071067811865476},
                                         {-1, 0}, {-0.7071067811865476, -0.7071067811865476},
                                         {0, -1}, {0.7071067811865476, -0.7071067811865476}};
  std::vector<glm::dvec2> out;
  for (const auto& u : kUnit) out.push_back(centre + r * glm::dvec2(u[0], u[1]));
  return out;
}

PlanLayout plan_layout(const FloorPlan& plan, std::span<const Exhibit> exhibits) {
  const double tol = kOnWallTolerance;
  using Key = std::array<double, 4>;
  std::map<Key, WallPiece> pieces;
  for (std::size_t r = 0; r < plan.rooms.size(); ++r) {
    const auto& poly = plan.rooms[r].polygon;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const glm::dvec2 p = poly[i], q = poly[(i + 1) % poly.size()];
      const double len = glm::length(q - p);
      // Split at every vertex of any room lying on this edge (shared walls, T-junctions).
      std::vector<std::pair<double, glm::dvec2>> cuts;
      for (const Room& other : plan.rooms)
        for (const glm::dvec2& v : other.polygon) {
          if (v == p || v == q) continue;
          const double s = along(v, p, q);
          if (s <= tol || s >= len - tol) continue;
          if (point_segment_distance(v, p, q) >= tol) continue;
          cuts.emplace_back(s, v);
        }
      std::sort(cuts.begin(), cuts.end(), [](const auto& x, const auto& y) {
        return x.first < y.first || (x.first == y.first && lex_less(x.second, y.second));
      });
      std::vector<glm::dvec2> chain{p};
      for (const auto& c : cuts)
        if (c.second != chain.back()) chain.push_back(c.second);
      if (q != chain.back()) chain.push_back(q);
      for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
        const glm::dvec2 u = chain[k], v = chain[k + 1];
        if (u == v) continue;
        const bool forward = lex_less(u, v);
        const glm::dvec2 a = forward ? u : v, b = forward ? v : u;
        auto [it, inserted] = pieces.try_emplace(Key{a.x, a.y, b.x, b.y});
        WallPiece& w = it->second;
        if (inserted) w.a = a, w.b = b;
        // Rooms are counter-clockwise, so the room lies left of its own edge direction.
        int& side = forward ? w.left_room : w.right_room;
        if (side < 0) side = int(r);
      }
    }
  }
  PlanLayout layout;
  std::vector<WallPiece>& out = layout.walls;
  out.reserve(pieces.size());
  for (auto& [key, w] : pieces) out.push_back(std::move(w));

  // Pieces meeting at each vertex, for the end cuts.
  std::map<std::array<double, 2>, std::vector<std::size_t>> at_vertex;
  for (std::size_t i = 0; i < out.size(); ++i) {
    at_vertex[{out[i].a.x, out[i].a.y}].push_back(i);
    at_vertex[{out[i].b.x, out[i].b.y}].push_back(i);
  }
  auto away = [&](std::size_t i, const glm::dvec2& v) {  // unit direction from v into piece i
    const WallPiece& w = out[i];
    return glm::normalize(v == w.a ? w.b - w.a : w.a - w.b);
  };
  auto opposite = [](const glm::dvec2& d, const glm::dvec2& e) {
    return std::fabs(cross(d, e)) < kCollinearSine && glm::dot(d, e) < 0.0;
  };
  const double half_t = 0.5 * plan.wall_thickness;
  std::vector<std::array<double, 2>> pillar_keys;
  for (std::size_t i = 0; i < out.size(); ++i) {
    WallPiece& w = out[i];
    const double L = glm::length(w.b - w.a);
    const glm::dvec2 n = left_of((w.b - w.a) / L);
    for (int end = 0; end < 2; ++end) {
      const glm::dvec2 v = end == 0 ? w.a : w.b;
      const glm::dvec2 d = away(i, v);
      const auto& here = at_vertex[{v.x, v.y}];
      std::vector<glm::dvec2> others;
      for (std::size_t j : here)
        if (j != i) others.push_back(away(j, v));
      // Cut line through point c with direction cd; s_left / s_right measured from v along d.
      double s_left = 0.0, s_right = 0.0;
      bool pillar = false;
      bool through = false;
      for (const glm::dvec2& o : others) through = through || opposite(d, o);
      if (!through) {
        // A straight wall passing through v (two other pieces in line), if any: this piece is
        // a stem that stops at its face. (At an X junction every piece has a straight
        // continuation, so all end flush at v, each inside the crossing wall's solid.)
        int tj = -1;
        for (std::size_t j = 0; j < others.size() && tj < 0; ++j)
          for (std::size_t k = j + 1; k < others.size(); ++k)
            if (opposite(others[j], others[k])) {
              tj = int(j);
              break;
            }
        glm::dvec2 c{0.0}, cd{0.0};
        bool have_cut = false;
        if (tj >= 0) {
          const glm::dvec2 ut = others[tj], nt = left_of(ut);
          const double side = glm::dot(d, nt);
          if (std::fabs(side) >= kStemMinSine) {
            c = v + (side > 0 ? half_t : -half_t) * nt;  // face of the straight wall
            cd = ut;
            have_cut = true;
          }
        } else if (others.size() == 1) {
          const glm::dvec2 o = others[0];
          if (glm::dot(d, o) <= kMitreMaxCos) {
            c = v;
            cd = glm::normalize(d + o);  // bisector; d + o != 0 since not opposite
            have_cut = true;
          }
        }
        if (have_cut) {
          // Offset lines of this piece: v + (+-half_t) n' + d s, with n' the left normal in
          // the a->b sense (the same n at both ends).
          s_left = meet(v + half_t * n, d, c, cd);
          s_right = meet(v - half_t * n, d, c, cd);
        } else {
          pillar = true;
        }
      }
      if (end == 0) {
        w.a_left = s_left, w.a_right = s_right;
      } else {
        w.b_left = L - s_left, w.b_right = L - s_right;
      }
      if (pillar) pillar_keys.push_back({v.x, v.y});
    }
  }
  std::sort(pillar_keys.begin(), pillar_keys.end());
  pillar_keys.erase(std::unique(pillar_keys.begin(), pillar_keys.end()), pillar_keys.end());
  for (const auto& k : pillar_keys) layout.pillars.push_back({k[0], k[1]});

  // Door openings: every room edge through the door centre, and the one wall piece it cuts
  // (the first whose interior holds the centre).
  for (std::size_t d = 0; d < plan.doors.size(); ++d) {
    const Door& door = plan.doors[d];
    DoorOpening o;
    o.width = door.width;
    o.height = door.height;
    for (std::size_t r = 0; r < plan.rooms.size(); ++r) {
      const auto& poly = plan.rooms[r].polygon;
      for (std::size_t e = 0; e < poly.size(); ++e) {
        const glm::dvec2 a = poly[e], b = poly[(e + 1) % poly.size()];
        if (!(point_segment_distance(door.at, a, b) < tol)) continue;
        if (o.edges.empty()) {
          o.u = (b - a) / geo::length(b - a);
          o.inward = left_of(o.u);  // rooms are counter-clockwise: interior on the left
        }
        o.edges.push_back({int(r), e, along(door.at, a, b)});
        if (std::find(o.rooms.begin(), o.rooms.end(), int(r)) == o.rooms.end())
          o.rooms.push_back(int(r));
      }
    }
    o.exterior = o.rooms.size() == 1;
    for (std::size_t k = 0; k < out.size(); ++k) {
      WallPiece& w = out[k];
      const double s = along(door.at, w.a, w.b);
      if (s > 0.0 && s < glm::length(w.b - w.a) &&
          point_segment_distance(door.at, w.a, w.b) < tol) {
        w.doors.push_back(int(d));
        o.piece = int(k);
        o.along = s;
        break;
      }
    }
    layout.doors.push_back(std::move(o));
  }
  for (WallPiece& w : out)
    std::sort(w.doors.begin(), w.doors.end(), [&](int x, int y) {
      const double sx = layout.doors[x].along, sy = layout.doors[y].along;
      return sx < sy || (sx == sy && x < y);
    });

  // Edge walls: each room edge minus the door intervals [s - w/2, s + w/2] cut into it.
  std::vector<std::vector<std::vector<std::pair<double, double>>>> cuts(plan.rooms.size());
  for (std::size_t r = 0; r < plan.rooms.size(); ++r) cuts[r].resize(plan.rooms[r].polygon.size());
  for (const DoorOpening& o : layout.doors)
    for (const EdgeCut& c : o.edges)
      cuts[std::size_t(c.room)][c.edge].push_back({c.s - 0.5 * o.width, c.s + 0.5 * o.width});
  std::vector<std::array<glm::dvec2, 2>> seen_edges;
  for (std::size_t r = 0; r < plan.rooms.size(); ++r) {
    const auto& poly = plan.rooms[r].polygon;
    for (std::size_t e = 0; e < poly.size(); ++e) {
      const glm::dvec2 a = poly[e], b = poly[(e + 1) % poly.size()];
      const double l = geo::length(b - a);
      if (!(l > 0)) continue;
      bool shared = false;
      for (const auto& se : seen_edges)
        shared = shared ||
                 (geo::length(se[0] - a) < kSameEdgeTolerance &&
                  geo::length(se[1] - b) < kSameEdgeTolerance) ||
                 (geo::length(se[0] - b) < kSameEdgeTolerance &&
                  geo::length(se[1] - a) < kSameEdgeTolerance);
      seen_edges.push_back({a, b});
      EdgeWall w;
      w.room = int(r);
      w.edge = e;
      w.a = a;
      w.u = (b - a) / l;
      w.shared_with_earlier_room = shared;
      auto& edge_cuts = cuts[r][e];
      std::sort(edge_cuts.begin(), edge_cuts.end());
      double s = 0;
      bool at_vertex = true;
      for (const auto& [c0, c1] : edge_cuts) {
        if (c0 > s + kSameEdgeTolerance) {
          w.s0 = s, w.s1 = std::min(c0, l), w.at_vertex0 = at_vertex, w.at_vertex1 = false;
          layout.edge_walls.push_back(w);
        }
        if (c1 > s) s = c1, at_vertex = false;
      }
      if (s < l - kSameEdgeTolerance) {
        w.s0 = s, w.s1 = l, w.at_vertex0 = at_vertex, w.at_vertex1 = true;
        layout.edge_walls.push_back(w);
      }
    }
  }

  for (std::size_t i = 0; i < exhibits.size(); ++i) {
    if (exhibits[i].kind != ExhibitKind::Pedestal) continue;
    layout.pedestals.push_back(pedestal_footprint(exhibits[i]));
    layout.pedestals.back().exhibit = int(i);
  }
  return layout;
}

}  // namespace synmov
