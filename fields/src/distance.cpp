// Distance fields: the paper's interest rays (with secondary emission at convex corners),
// 8-neighbour Dijkstra, fast marching, and the exact visibility-graph reference on every cell.
// docs/fields.md describes the algorithms and their cost.
#include <algorithm>
#include <cmath>
#include <queue>
#include <string>

#include "field_detail.h"
#include "geometry.h"
#include "grid_detail.h"
#include "synmov/fields.h"

namespace synmov::fields {

using namespace detail;

namespace {

/// Rays are split until neighbouring rays are at most this many cells apart where they end, so
/// every cell a ray fan covers is crossed by some ray.
constexpr double kRaySpacingCells = 0.7;
/// Smallest angle in radians between two rays of a fan (stops the split at degenerate ends).
constexpr double kMinRayAngle = 1e-7;
/// Extra angle in radians on the open side of a secondary emitter's shadow wedge, so that ties
/// between two parents do not leave a sliver of cells unreached.
constexpr double kWedgePad = 0.05;
/// Directions within this many radians of a corner's obstacle edge run along that edge.
constexpr double kAngleEps = 1e-9;
/// Cap, in cells, of the line-of-sight allowance at a corner for lines grazing its edges.
constexpr double kMaxGrazeCells = 24.0;
/// A ray marks a cell only when it passes within this many cells of the cell centre; fans keep
/// rays kRaySpacingCells apart, so every centre of the lit region is within half that of one.
constexpr double kHitCells = 0.5;
/// Margin, in cells, by which an existing value must beat a ray for the ray to stop.
constexpr double kBeatenCells = 1.0;
/// Metres a ray origin is moved into free space (far below any cell size).
constexpr double kNudge = 1e-7;
/// Window half size, in cells, of the descent's escape search.
constexpr int kEscapeCells = 3;
/// A free cell crossed for at least this many cells' length ends a ray's launch.
constexpr double kLaunchCross = 0.25;
/// Values below the current one by less than this (metres) do not replace it.
constexpr double kImprove = 1e-9;
constexpr std::uint8_t kUnreached = 255;
constexpr int kMaxGeneration = 254;

using Heap = std::priority_queue<std::pair<double, int>, std::vector<std::pair<double, int>>,
                                 std::greater<std::pair<double, int>>>;

const int kNb8[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};

}  // namespace

FieldMethod parse_field_method(std::string_view name) {
  if (name == "paper" || name == "rays") return FieldMethod::InterestRays;
  if (name == "dijkstra") return FieldMethod::Dijkstra8;
  if (name == "fmm") return FieldMethod::FastMarching;
  if (name == "exact") return FieldMethod::ExactVisibilityGraph;
  throw Error("fields: unknown field method '" + std::string(name) +
              "' (expected paper, dijkstra, fmm or exact)");
}

std::string_view field_method_name(FieldMethod method) {
  switch (method) {
    case FieldMethod::InterestRays:
      return "paper";
    case FieldMethod::Dijkstra8:
      return "dijkstra";
    case FieldMethod::FastMarching:
      return "fmm";
    case FieldMethod::ExactVisibilityGraph:
      return "exact";
  }
  return "?";
}

struct FieldBuilder {
  const FloorGrid& g;
  const FieldSource& src;
  std::vector<double> W;  // working distances, metres
  std::vector<std::uint8_t>& gen;
  FieldStats& st;
  double h;
  double far;
  /// Per grid corner, the obstacles touching it (for the grazing test of rays).
  std::vector<std::vector<int>> corner_obstacles;
  std::vector<std::pair<double, int>> grazed;  // scratch of cast()

  FieldBuilder(const FloorGrid& grid, const FieldSource& s, std::vector<std::uint8_t>& generation,
               FieldStats& stats)
      : g(grid), src(s), W(std::size_t(grid.cell_count()), kInf), gen(generation), st(stats) {
    h = g.cell_size();
    far = h * std::sqrt(double(g.nx()) * g.nx() + double(g.ny()) * g.ny()) + h;
    gen.assign(W.size(), kUnreached);
  }

  std::vector<Seed> seed() {
    std::vector<Seed> seeds = source_seeds(g, src);
    for (const Seed& s : seeds) {
      W[s.index] = s.value;
      gen[s.index] = 0;
    }
    st.seeds = int(seeds.size());
    return seeds;
  }

  /// Makes the field walkable on the grid: cells not connected to a seed by allowed moves
  /// (8-neighbour, no corner cutting) become unreached, and every other non-seed cell without a
  /// strictly lower allowed neighbour is raised to min(neighbour + step), repeatedly (depression
  /// filling), so that a descent never ends in a false minimum.
  void drain(const std::vector<Seed>& seeds) {
    const std::size_t N = W.size();
    std::vector<std::uint8_t> mark(N, 0);  // 1 connected, 2 seed
    std::vector<int> queue;
    for (const Seed& s : seeds) {
      mark[s.index] = 2;
      queue.push_back(s.index);
    }
    const double diag = h * std::sqrt(2.0);
    auto neighbours = [&](int k, auto&& visit) {
      const int i = k % g.nx(), j = k / g.nx();
      for (const auto& o : kNb8) {
        const int a = i + o[0], b = j + o[1];
        if (!g.is_free(a, b) || !diagonal_ok(i, j, o[0], o[1])) continue;
        visit(g.index(a, b), (o[0] != 0 && o[1] != 0) ? diag : h);
      }
    };
    for (std::size_t head = 0; head < queue.size(); ++head)
      neighbours(queue[head], [&](int q, double) {
        if (mark[q] || !std::isfinite(W[q])) return;
        mark[q] = 1;
        queue.push_back(q);
      });
    for (std::size_t k = 0; k < N; ++k)
      if (!mark[k] && std::isfinite(W[k])) {
        W[k] = kInf;
        gen[k] = kUnreached;
      }
    std::vector<std::uint8_t> queued(N, 0);
    std::vector<int> work;
    for (int k : queue)
      if (mark[k] == 1) {
        work.push_back(k);
        queued[k] = 1;
      }
    for (std::size_t head = 0; head < work.size(); ++head) {
      const int k = work[head];
      queued[k] = 0;
      bool lower = false;
      double m = kInf;
      int from = -1;
      neighbours(k, [&](int q, double step) {
        if (W[q] < W[k]) lower = true;
        if (W[q] + step < m) {
          m = W[q] + step;
          from = q;
        }
      });
      if (lower || from < 0) continue;
      W[k] = m;
      gen[k] = gen[from];
      ++st.drained;
      neighbours(k, [&](int q, double) {
        if (mark[q] == 1 && !queued[q]) {
          queued[q] = 1;
          work.push_back(q);
        }
      });
    }
  }

  bool diagonal_ok(int i, int j, int di, int dj) const {
    return di == 0 || dj == 0 || (g.is_free(i + di, j) && g.is_free(i, j + dj));
  }

  /// 8-neighbour Dijkstra from the cells in `heap` (lazy deletion); generations are inherited.
  void dijkstra(Heap& heap, bool count_repairs) {
    const double diag = h * std::sqrt(2.0);
    while (!heap.empty()) {
      const auto [d, k] = heap.top();
      heap.pop();
      if (d > W[k]) continue;
      const int i = k % g.nx(), j = k / g.nx();
      for (const auto& o : kNb8) {
        const int a = i + o[0], b = j + o[1];
        if (!g.is_free(a, b) || !diagonal_ok(i, j, o[0], o[1])) continue;
        const int q = g.index(a, b);
        const double v = d + ((o[0] != 0 && o[1] != 0) ? diag : h);
        if (v < W[q] - kImprove) {
          W[q] = v;
          gen[q] = gen[k];
          if (count_repairs) ++st.repaired;
          heap.push({v, q});
        }
      }
    }
  }

  void run_dijkstra() {
    Heap heap;
    const std::vector<Seed> seeds = seed();
    for (const Seed& s : seeds) heap.push({s.value, s.index});
    dijkstra(heap, false);
    visibility_generations(seeds);
  }

  // ---- Fast marching ------------------------------------------------------------------------

  void run_fmm(int order) {
    std::vector<std::uint8_t> known(W.size(), 0);
    Heap heap;
    const std::vector<Seed> seeds = seed();
    for (const Seed& s : seeds) heap.push({s.value, s.index});
    auto val = [&](int a, int b) -> double {
      if (!g.is_free(a, b)) return kInf;
      const int q = g.index(a, b);
      return known[q] ? W[q] : kInf;
    };
    auto solve = [&](int i, int j) {
      // Per axis: (alpha, beta, t1) of alpha (T - beta)^2, the upwind neighbour value t1.
      double alpha[2], beta[2], t1v[2];
      int n = 0;
      for (int axis = 0; axis < 2; ++axis) {
        const int dx = axis == 0 ? 1 : 0, dy = axis == 0 ? 0 : 1;
        const double m1 = val(i - dx, j - dy), p1 = val(i + dx, j + dy);
        int side = 0;
        double t1 = kInf;
        if (m1 < t1) {
          t1 = m1;
          side = -1;
        }
        if (p1 < t1) {
          t1 = p1;
          side = 1;
        }
        if (side == 0) continue;
        const double t2 = order >= 2 ? val(i + 2 * side * dx, j + 2 * side * dy) : kInf;
        if (t2 <= t1) {
          alpha[n] = 9.0 / (4.0 * h * h);
          beta[n] = (4.0 * t1 - t2) / 3.0;
        } else {
          alpha[n] = 1.0 / (h * h);
          beta[n] = t1;
        }
        t1v[n] = t1;
        ++n;
      }
      if (n == 0) return kInf;
      double single = kInf;
      for (int k = 0; k < n; ++k) single = std::min(single, beta[k] + 1.0 / std::sqrt(alpha[k]));
      if (n == 1) return single;
      const double A = alpha[0] + alpha[1];
      const double B = alpha[0] * beta[0] + alpha[1] * beta[1];
      const double C = alpha[0] * beta[0] * beta[0] + alpha[1] * beta[1] * beta[1];
      const double disc = B * B - A * (C - 1.0);
      if (disc < 0) return single;
      const double t = (B + std::sqrt(disc)) / A;
      if (t < std::max(t1v[0], t1v[1])) return single;
      return std::min(t, single);
    };
    while (!heap.empty()) {
      const auto [d, k] = heap.top();
      heap.pop();
      if (known[k] || d > W[k]) continue;
      known[k] = 1;
      const int i = k % g.nx(), j = k / g.nx();
      for (int o = 0; o < 4; ++o) {
        const int a = i + kNb8[o][0], b = j + kNb8[o][1];
        if (!g.is_free(a, b)) continue;
        const int q = g.index(a, b);
        if (known[q]) continue;
        const double t = solve(a, b);
        if (t < W[q] - kImprove) {
          W[q] = t;
          gen[q] = 0;
          heap.push({t, q});
        }
      }
    }
    visibility_generations(seeds);
  }

  // ---- Interest rays -------------------------------------------------------------------------

  /// Casts one ray from o along unit d; every free cell it crosses gets value(centre) if lower.
  /// A blocked cell stops the ray, except (a) within the launch allowance before the ray has
  /// properly crossed a free cell, and (b) within kMaxGrazeCells of o, a cell whose centre lies
  /// in the raster of an obstacle that `owners` lists (the obstacles touching o): a ray leaving a
  /// corner or source edge at a shallow angle runs through that obstacle's rasterized staircase.
  /// Rays only leave into free directions, so neither lets a ray through another obstacle.
  /// Returns the distance travelled to the last free cell.
  template <class Value>
  double cast(glm::dvec2 o, glm::dvec2 d, int generation, std::vector<double>& target,
              std::vector<std::uint8_t>& gens, const std::vector<int>& owners, Value&& value) {
    ++st.rays;
    const double allow = kLaunchCells * h, graze = kMaxGrazeCells * h;
    const auto& obs = g.obstacles();
    bool launched = false;
    double reached = 0;
    // Corners the ray passes within kHitCells of: a cell centre beyond such a corner, on its
    // obstacle's side, can be hidden although the ray passes near it (checked exactly below).
    grazed.clear();
    if (!corner_obstacles.empty())
      for (std::size_t q = 0; q < g.corners().size(); ++q) {
        const glm::dvec2 v = g.corners()[q].at - o;
        const double t = geo::dot(v, d);
        // (t beyond the nudge: the corner a fan starts from does not hide its own rays)
        if (t > 10 * kNudge && std::abs(geo::cross(d, v)) <= kHitCells * h + kGeomEps)
          grazed.push_back({t, int(q)});
      }
    traverse(g, o, d, far, [&](int i, int j, double t0, double t1) {
      ++st.ray_cells;
      const int k = g.index(i, j);
      if (!g.is_free_index(k)) {
        if (!launched && t0 < allow) return true;
        if (t0 < graze) {
          const glm::dvec2 c = g.cell_centre(i, j);
          for (int q : owners)
            if (geo::inside_convex_grown(c, obs[q].raster, kGeomEps)) {
              return true;
            }
        }
        return false;
      }
      // The launch ends in the first free cell the ray really crosses: a corner on a cell
      // boundary may round into a free cell the ray only grazes before entering the obstacle.
      if (t1 - t0 >= kLaunchCross * h) launched = true;
      reached = t1;
      // Only cells whose centre the ray passes near take its value: a ray clipping the corner of
      // a cell beside an obstacle corner does not see that cell's centre, and an underestimate
      // there would spread along a diagonal in the repair pass.
      const glm::dvec2 c = g.cell_centre(i, j);
      const double off = geo::cross(d, c - o);
      if (std::abs(off) > kHitCells * h) return true;
      if (!grazed.empty()) {
        const double tc = geo::dot(c - o, d);
        for (const auto& [tq, q] : grazed) {
          if (tq >= tc) continue;
          for (int ob : corner_obstacles[q])
            if (geo::segment_hits_convex(obs[ob].shape, o, c, kGeomEps)) return true;
        }
      }
      const double v = value(c);
      // Beaten: a cell already nearer the source than this ray makes it by more than a cell
      // reaches everything further along the ray at least as well (triangle inequality; the
      // margin covers the half-cell offset of centres from the ray), so the ray stops.
      if (launched && target[k] + kBeatenCells * h < v) return false;
      if (v < target[k] - kImprove) {
        target[k] = v;
        gens[k] = std::uint8_t(generation);
      }
      return true;
    });
    return reached;
  }

  /// Obstacles whose shape touches convex polygon `poly` (a point when it has one vertex).
  std::vector<int> touching(const Polygon& poly) const {
    std::vector<int> out;
    const auto& obs = g.obstacles();
    for (std::size_t q = 0; q < obs.size(); ++q) {
      bool touch = false;
      for (const glm::dvec2 v : poly)
        touch = touch || geo::inside_convex_grown(v, obs[q].shape, kGeomEps);
      if (!touch && poly.size() >= 3) touch = geo::convex_overlap(obs[q].shape, poly, -kGeomEps);
      if (touch) out.push_back(int(q));
    }
    return out;
  }

  /// A fan of rays from o over angles [a0, a1], split until neighbours end < spacing apart.
  template <class Value>
  void fan(glm::dvec2 o, double a0, double a1, int generation, std::vector<double>& target,
           std::vector<std::uint8_t>& gens, const std::vector<int>& owners, Value&& value) {
    const double spacing = kRaySpacingCells * h;
    // Rays start a hair into the fan's free side so that an origin exactly on a cell boundary
    // (a corner on the grid lines) starts in the free cell, not in whichever cell rounding picks.
    o += kNudge * dir(0.5 * (a0 + a1));
    const int n0 = std::max(2, int(std::ceil((a1 - a0) / (kPi / 16)))) + 1;
    struct Ray {
      double a, l;
    };
    std::vector<Ray> first(n0);
    for (int k = 0; k < n0; ++k) {
      const double a = a0 + (a1 - a0) * k / (n0 - 1);
      first[k] = {a, cast(o, dir(a), generation, target, gens, owners, value)};
    }
    std::vector<std::pair<Ray, Ray>> stack;
    for (int k = n0 - 1; k > 0; --k) stack.push_back({first[k - 1], first[k]});
    while (!stack.empty()) {
      const auto [ra, rb] = stack.back();
      stack.pop_back();
      if ((rb.a - ra.a) * std::max(ra.l, rb.l) <= spacing || rb.a - ra.a < kMinRayAngle) continue;
      const double m = 0.5 * (ra.a + rb.a);
      const Ray rm{m, cast(o, dir(m), generation, target, gens, owners, value)};
      stack.push_back({rm, rb});
      stack.push_back({ra, rm});
    }
  }

  /// Primary emission: parallel rays along each emitting edge's normal and a fan from each
  /// vertex of an emitting edge over its exterior angle; values are exact distances to the source.
  void primary(std::vector<double>& target, std::vector<std::uint8_t>& gens) {
    const std::vector<int> source_owners = touching(src.shape);
    auto value = [this](glm::dvec2 c) { return src.distance(c); };
    const std::size_t n = src.shape.size();
    const double spacing = kRaySpacingCells * h;
    for (std::size_t k = 0; k < n; ++k) {
      if (!src.emits[k]) continue;
      const glm::dvec2 a = src.shape[k], b = src.shape[(k + 1) % n];
      const double l = geo::length(b - a);
      if (l <= 0) continue;
      const glm::dvec2 out((b - a).y / l, -(b - a).x / l);
      const int m = int(std::ceil(l / spacing)) + 1;
      for (int s = 0; s <= m; ++s)
        cast(a + (b - a) * (double(s) / m) + kNudge * out, out, 0, target, gens, source_owners,
             value);
    }
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t prev = (k + n - 1) % n;
      if (!src.emits[k] && !src.emits[prev]) continue;
      const glm::dvec2 v = src.shape[k];
      const glm::dvec2 ep = v - src.shape[prev], en = src.shape[(k + 1) % n] - v;
      const double a0 = det::atan2(-ep.x, ep.y);  // outward normal (ep.y, -ep.x)
      double a1 = det::atan2(-en.x, en.y);
      while (a1 < a0) a1 += kTwoPi;
      fan(v, a0, a1, 0, target, gens, source_owners, value);
    }
  }

  /// True when direction v leaves corner c into free space (outside its blocked arc).
  static bool leaves_free(const Corner& c, glm::dvec2 v) {
    const double t = det::atan2(v.y, v.x);
    const double rel = wrap_angle(t - c.blocked_from);  // along an edge counts as free
    return rel <= kAngleEps || rel >= c.blocked_to - c.blocked_from - kAngleEps ||
           rel >= kTwoPi - kAngleEps;
  }

  /// Grid line of sight between two secondary emitters (or a source point, ca == nullptr, and
  /// an emitter). Blocked cells are forgiven within the launch allowance of either end, and,
  /// within kMaxGrazeCells of an end, when their centre lies in the raster of an obstacle that
  /// owns that end's corner: a line leaving a corner at a shallow angle to one of its edges runs
  /// through that edge's rasterized staircase for about a cell / sin(angle). A line must leave
  /// each corner into free space, so the forgiveness cannot carry it into its own obstacle.
  bool emitter_sight(glm::dvec2 a, const Corner* ca, const std::vector<int>* oa, glm::dvec2 b,
                     const Corner& cb, const std::vector<int>& ob) const {
    if (ca && !leaves_free(*ca, b - a)) return false;
    if (!leaves_free(cb, a - b)) return false;
    const double L = geo::length(b - a);
    if (L <= 0) return true;
    const auto c0 = g.cell_at(a), c1 = g.cell_at(b);
    if (!c0 || !c1) return false;
    const double allow = kLaunchCells * h, graze = kMaxGrazeCells * h;
    const auto& obs = g.obstacles();
    auto owned = [&](const std::vector<int>& owners, glm::dvec2 p) {
      for (int o : owners)
        if (geo::inside_convex_grown(p, obs[o].raster, kGeomEps)) return true;
      return false;
    };
    bool clear = true, reached = false;
    traverse(g, a, (b - a) / L, L, [&](int i, int j, double t0, double t1) {
      if (t1 >= L) reached = true;
      if (g.is_free(i, j) || t0 < allow || t1 > L - allow) return true;
      const glm::dvec2 p = g.cell_centre(i, j);
      if ((oa && t0 < graze && owned(*oa, p)) || (t1 > L - graze && owned(ob, p))) return true;
      clear = false;
      return false;
    });
    return clear && reached;
  }

  void prepare_rays() {
    corner_obstacles.clear();
    for (const Corner& c : g.corners()) corner_obstacles.push_back(touching(Polygon{c.at}));
  }

  void run_rays() {
    prepare_rays();
    const std::vector<Seed> seeds = seed();
    primary(W, gen);
    // Secondary emitters: convex corners of the free space, not on the source itself.
    std::vector<const Corner*> em;
    for (const Corner& c : g.corners()) {
      bool on_source = false;
      const std::size_t n = src.shape.size();
      for (std::size_t k = 0; k < n; ++k)
        if (geo::point_segment_distance(c.at, src.shape[k], src.shape[(k + 1) % n]) < 1e-7)
          on_source = true;
      if (!on_source && g.cell_at(c.at)) em.push_back(&c);
    }
    const std::size_t V = em.size();
    // Obstacles owning each emitter's corner (it is one of their vertices).
    std::vector<std::vector<int>> owners(V);
    for (std::size_t k = 0; k < V; ++k) owners[k] = touching(Polygon{em[k]->at});
    std::vector<double> d(V, kInf);
    std::vector<int> parent(V, -1);
    std::vector<glm::dvec2> from(V);
    for (std::size_t k = 0; k < V; ++k) {
      glm::dvec2 q;
      const double dq = src.distance(em[k]->at, &q);
      if (std::isfinite(dq) &&
          (dq == 0 || emitter_sight(q, nullptr, nullptr, em[k]->at, *em[k], owners[k]))) {
        d[k] = dq;
        from[k] = q;
      }
    }
    // Dijkstra over the emitters with grid lines of sight (V is small: O(V^2) selection).
    std::vector<bool> done(V, false);
    std::vector<std::size_t> order;
    for (;;) {
      std::size_t best = V;
      for (std::size_t k = 0; k < V; ++k)
        if (!done[k] && std::isfinite(d[k]) && (best == V || d[k] < d[best])) best = k;
      if (best == V) break;
      done[best] = true;
      order.push_back(best);
      for (std::size_t k = 0; k < V; ++k) {
        if (done[k]) continue;
        const double v = d[best] + geo::length(em[k]->at - em[best]->at);
        if (v < d[k] - kImprove &&
            emitter_sight(em[best]->at, em[best], &owners[best], em[k]->at, *em[k], owners[k])) {
          d[k] = v;
          parent[k] = int(best);
          from[k] = em[best]->at;
        }
      }
    }
    std::vector<int> egen(V, 0);
    for (std::size_t k : order) {
      const Corner& c = *em[k];
      egen[k] = std::min(kMaxGeneration, parent[k] < 0 ? 1 : egen[parent[k]] + 1);
      const glm::dvec2 u = c.at - from[k];
      if (geo::length(u) < kGeomEps) continue;
      const double tu = wrap_angle(det::atan2(u.y, u.x));
      const double b0 = wrap_angle(c.blocked_from), width = c.blocked_to - c.blocked_from;
      double a0, a1;
      if (wrap_angle(tu - b0) < width) {
        // Head-on: the parent's ray hits the corner; emit over every free direction.
        a0 = b0 + width;
        a1 = b0 + kTwoPi;
      } else if (wrap_angle(b0 - tu) < kPi) {
        a0 = tu - kWedgePad;  // shadow on the counter-clockwise side, up to the obstacle
        a1 = tu + wrap_angle(b0 - tu);
      } else {
        a1 = tu + kWedgePad;  // shadow on the clockwise side
        a0 = tu - wrap_angle(tu - (b0 + width));
      }
      ++st.emitters;
      const double base = d[k];
      const glm::dvec2 o = c.at;
      fan(o, a0, a1, egen[k], W, gen, owners[k],
          [base, o](glm::dvec2 x) { return base + geo::length(x - o); });
    }
    // Repair: 8-neighbour relaxation from every cell that can lower a neighbour (fills cells no
    // ray crossed and removes ray-sampling noise; "every pixel acts as a new source").
    Heap heap;
    const double diag = h * std::sqrt(2.0);
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const int k = g.index(i, j);
        if (!std::isfinite(W[k])) continue;
        for (const auto& o : kNb8) {
          const int a = i + o[0], b = j + o[1];
          if (!g.is_free(a, b) || !diagonal_ok(i, j, o[0], o[1])) continue;
          const double step = (o[0] != 0 && o[1] != 0) ? diag : h;
          if (W[k] + step < W[g.index(a, b)] - kImprove) {
            heap.push({W[k], k});
            break;
          }
        }
      }
    dijkstra(heap, true);
    drain(seeds);
  }

  /// For methods without emission: generation 0 where a primary ray (or a seed) reaches, 1
  /// elsewhere.
  void visibility_generations(const std::vector<Seed>& seeds) {
    std::vector<double> vis(W.size(), kInf);
    std::vector<std::uint8_t> vg(W.size(), kUnreached);
    prepare_rays();
    primary(vis, vg);
    for (const Seed& s : seeds) vg[s.index] = 0;
    for (std::size_t k = 0; k < W.size(); ++k)
      gen[k] = !std::isfinite(W[k]) ? kUnreached : (vg[k] != kUnreached ? 0 : 1);
  }
};

DistanceField DistanceField::compute(std::shared_ptr<const FloorGrid> grid,
                                     const FieldSource& source, const FieldOptions& options) {
  if (!grid) throw Error("fields: DistanceField::compute needs a grid");
  if (!(options.depression > 0 && options.depression <= 1))
    throw Error("fields: depression (kappa) must be in (0, 1]");
  if (options.fmm_order != 1 && options.fmm_order != 2)
    throw Error("fields: fmm_order must be 1 or 2");
  if (source.shape.size() < 3 || source.emits.size() != source.shape.size())
    throw Error("fields: source '" + source.id + "' needs a convex polygon and one flag per edge");
  DistanceField f;
  f.grid_ = grid;
  f.source_ = source;
  f.method_ = options.method;
  f.kappa_ = options.depression;
  FieldBuilder b(*grid, source, f.generation_, f.stats_);
  switch (options.method) {
    case FieldMethod::InterestRays:
      b.run_rays();
      break;
    case FieldMethod::Dijkstra8:
      b.run_dijkstra();
      break;
    case FieldMethod::FastMarching:
      b.run_fmm(options.fmm_order);
      break;
    case FieldMethod::ExactVisibilityGraph: {
      const ExactReference ref(*grid, source);
      for (int j = 0; j < grid->ny(); ++j)
        for (int i = 0; i < grid->nx(); ++i) {
          if (!grid->is_free(i, j)) continue;
          const glm::dvec2 c = grid->cell_centre(i, j);
          const int k = grid->index(i, j);
          b.W[k] = ref.distance(c);
          if (std::isfinite(b.W[k])) {
            const double direct = source.distance(c);
            b.gen[k] = std::abs(direct - b.W[k]) <= 1e-9 ? 0 : 1;
          }
        }
      b.drain(source_seeds(*grid, source));
      break;
    }
  }
  f.values_.resize(b.W.size());
  for (std::size_t k = 0; k < b.W.size(); ++k) f.values_[k] = float(b.W[k]);
  return f;
}

double DistanceField::lambda(int i, int j) const {
  const int g = generation(i, j);
  if (g == kUnreached) return 0.0;
  return det::pow(kappa_, double(g));
}

double DistanceField::distance_at(glm::dvec2 p) const {
  const FloorGrid& g = *grid_;
  const double h = g.cell_size();
  const double gx = (p.x - g.origin().x) / h - 0.5, gy = (p.y - g.origin().y) / h - 0.5;
  if (!std::isfinite(gx) || !std::isfinite(gy)) return kInf;
  const int i0 = int(std::floor(gx)), j0 = int(std::floor(gy));
  const double fx = gx - i0, fy = gy - j0;
  double sum = 0, wsum = 0;
  for (int dj = 0; dj < 2; ++dj)
    for (int di = 0; di < 2; ++di) {
      const int i = i0 + di, j = j0 + dj;
      if (!g.in_bounds(i, j)) continue;
      const double v = at(i, j);
      if (!std::isfinite(v)) continue;
      const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy);
      sum += w * v;
      wsum += w;
    }
  if (wsum > 1e-12) return sum / wsum;
  const auto c = g.cell_at(p);
  return c ? double(at(c->x, c->y)) : kInf;
}

double DistanceField::lambda_at(glm::dvec2 p) const {
  const auto c = grid_->cell_at(p);
  return c ? lambda(c->x, c->y) : 0.0;
}

glm::dvec2 DistanceField::gradient_at(glm::dvec2 p) const {
  const FloorGrid& g = *grid_;
  const double h = g.cell_size();
  auto val = [&](int i, int j) { return g.in_bounds(i, j) ? double(at(i, j)) : kInf; };
  auto cell_grad = [&](int i, int j) {
    const double c = val(i, j);
    glm::dvec2 r(0.0);
    for (int axis = 0; axis < 2; ++axis) {
      const int dx = axis == 0, dy = axis == 1;
      const double m = val(i - dx, j - dy), q = val(i + dx, j + dy);
      const bool hm = std::isfinite(m), hq = std::isfinite(q);
      double v = 0;
      if (hm && hq)
        v = (q - m) / (2 * h);
      else if (hq)
        v = (q - c) / h;
      else if (hm)
        v = (c - m) / h;
      r[axis] = v;
    }
    return r;
  };
  const double gx = (p.x - g.origin().x) / h - 0.5, gy = (p.y - g.origin().y) / h - 0.5;
  if (!std::isfinite(gx) || !std::isfinite(gy)) return glm::dvec2(0.0);
  const int i0 = int(std::floor(gx)), j0 = int(std::floor(gy));
  const double fx = gx - i0, fy = gy - j0;
  glm::dvec2 sum(0.0);
  double wsum = 0;
  for (int dj = 0; dj < 2; ++dj)
    for (int di = 0; di < 2; ++di) {
      const int i = i0 + di, j = j0 + dj;
      if (!std::isfinite(val(i, j))) continue;
      const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy);
      sum += w * cell_grad(i, j);
      wsum += w;
    }
  if (wsum > 1e-12) return sum / wsum;
  const auto c = g.cell_at(p);
  if (c && std::isfinite(val(c->x, c->y))) return cell_grad(c->x, c->y);
  return glm::dvec2(0.0);
}

namespace {

/// Breadth-first search over allowed moves (8-neighbour, no corner cutting) within kEscapeCells of
/// cell c for the nearest cell lower than c; returns the first move toward it, or (-1, -1).
glm::ivec2 escape_step(const DistanceField& field, glm::ivec2 c) {
  const FloorGrid& g = field.grid();
  const int w = 2 * kEscapeCells + 1;
  std::vector<int> first(std::size_t(w) * w, -1);  // index of the first move, per window cell
  std::vector<glm::ivec2> queue{c};
  auto slot = [&](glm::ivec2 q) {
    return (q.y - c.y + kEscapeCells) * w + (q.x - c.x + kEscapeCells);
  };
  first[slot(c)] = 8;  // the start
  const double d0 = field.at(c.x, c.y);
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const glm::ivec2 q = queue[head];
    for (int o = 0; o < 8; ++o) {
      const glm::ivec2 r(q.x + kNb8[o][0], q.y + kNb8[o][1]);
      if (std::abs(r.x - c.x) > kEscapeCells || std::abs(r.y - c.y) > kEscapeCells) continue;
      if (!g.is_free(r.x, r.y) || first[slot(r)] != -1) continue;
      if (kNb8[o][0] != 0 && kNb8[o][1] != 0 && !(g.is_free(r.x, q.y) && g.is_free(q.x, r.y)))
        continue;
      first[slot(r)] = head == 0 ? o : first[slot(q)];
      if (field.at(r.x, r.y) < d0)
        return {c.x + kNb8[first[slot(r)]][0], c.y + kNb8[first[slot(r)]][1]};
      queue.push_back(r);
    }
  }
  return {-1, -1};
}

}  // namespace

glm::dvec2 descend(const DistanceField& field, glm::dvec2 p, double length) {
  const FloorGrid& g = field.grid();
  const double h = g.cell_size();
  // A step is allowed when it ends in a free cell and, when it crosses diagonally into the next
  // cell, both cells beside the diagonal are free (no corner cutting).
  auto step_ok = [&](glm::dvec2 a, glm::dvec2 b) {
    const auto ca = g.cell_at(a), cb = g.cell_at(b);
    if (!cb || !g.is_free(cb->x, cb->y)) return false;
    if (!ca) return false;
    const int di = cb->x - ca->x, dj = cb->y - ca->y;
    if (std::abs(di) > 1 || std::abs(dj) > 1) return false;
    if (di != 0 && dj != 0) return g.is_free(ca->x + di, ca->y) && g.is_free(ca->x, ca->y + dj);
    return true;
  };
  double remaining = length;
  while (remaining > 0) {
    const double s = std::min(0.5 * h, remaining);
    const double d0 = field.distance_at(p);
    if (!std::isfinite(d0)) return p;
    const glm::dvec2 grad = field.gradient_at(p);
    const double gl = geo::length(grad);
    bool moved = false;
    if (gl > 1e-9) {
      const glm::dvec2 dirn = -grad / gl;
      const glm::dvec2 tries[3] = {p + s * dirn, p + s * glm::dvec2(dirn.x >= 0 ? 1.0 : -1.0, 0.0),
                                   p + s * glm::dvec2(0.0, dirn.y >= 0 ? 1.0 : -1.0)};
      // Slide along an obstacle: the axis with the larger component first.
      const int order[3] = {0, std::abs(dirn.x) >= std::abs(dirn.y) ? 1 : 2,
                            std::abs(dirn.x) >= std::abs(dirn.y) ? 2 : 1};
      for (int k : order) {
        const glm::dvec2 q = tries[k];
        if (step_ok(p, q) && field.distance_at(q) < d0) {
          p = q;
          moved = true;
          break;
        }
      }
    }
    if (!moved) {
      // Toward the lowest 8-neighbour cell centre; where none is lower (a cell whose geometric
      // shortest path cuts the corner of a blocked cell), toward the first step of the shortest
      // move sequence, within kEscapeCells, that reaches a lower cell.
      const auto c = g.cell_at(p);
      if (!c) return p;
      double best = field.at(c->x, c->y);
      int bi = -1, bj = -1;
      for (const auto& o : kNb8) {
        const int a = c->x + o[0], b = c->y + o[1];
        if (!g.is_free(a, b)) continue;
        if (o[0] != 0 && o[1] != 0 &&
            !(g.is_free(c->x + o[0], c->y) && g.is_free(c->x, c->y + o[1])))
          continue;
        if (field.at(a, b) < best) {
          best = field.at(a, b);
          bi = a;
          bj = b;
        }
      }
      if (bi < 0) {
        const glm::ivec2 step = escape_step(field, *c);
        if (step.x >= 0) {
          bi = step.x;
          bj = step.y;
        }
      }
      glm::dvec2 target = bi >= 0 ? g.cell_centre(bi, bj) : g.cell_centre(c->x, c->y);
      const glm::dvec2 to = target - p;
      const double tl = geo::length(to);
      if (tl < 1e-12) return p;  // at the local minimum (the source)
      const glm::dvec2 q = tl <= s ? target : p + to * (s / tl);
      if (!step_ok(p, q)) return p;
      p = q;
    }
    remaining -= s;
  }
  return p;
}

}  // namespace synmov::fields
