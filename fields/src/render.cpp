// Pictures of fields and tours, and the tour CSV.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "geometry.h"
#include "synmov/fields.h"

namespace synmov::fields {

using namespace detail;

namespace {

/// Contrast curve of the heat map: shade = attraction^kShadeGamma (attraction in (0, 1]).
constexpr double kShadeGamma = 0.35;

using Rgb = std::array<std::uint8_t, 3>;
constexpr Rgb kWall{70, 45, 30}, kPedestal{190, 150, 100}, kOutside{200, 200, 200},
    kUnreached{255, 205, 205}, kFloor{255, 255, 255}, kStrong{10, 20, 80}, kRed{220, 20, 20};

/// Pixel <-> world mapping over the grid's bounds.
struct Canvas {
  const FloorGrid& g;
  int w, h;
  double scale;  // pixels per metre
  Image<std::uint8_t> img;
  Canvas(const FloorGrid& grid, int max_side) : g(grid) {
    if (max_side < 16 || max_side > 16384)
      throw Error("fields: picture size must be in [16, 16384]");
    const double ex = g.nx() * g.cell_size(), ey = g.ny() * g.cell_size();
    scale = max_side / std::max(ex, ey);
    w = std::max(1, int(std::ceil(ex * scale)));
    h = std::max(1, int(std::ceil(ey * scale)));
    img = Image<std::uint8_t>(w, h, 3, 0);
  }
  glm::dvec2 world(int x, int y) const {
    return g.origin() + glm::dvec2((x + 0.5) / scale, (h - y - 0.5) / scale);
  }
  glm::dvec2 pixel(glm::dvec2 p) const {
    return {(p.x - g.origin().x) * scale - 0.5, h - (p.y - g.origin().y) * scale - 0.5};
  }
  void put(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    for (int k = 0; k < 3; ++k) img.at(x, y, k) = c[k];
  }
  void dot(glm::dvec2 p, int r, Rgb c) {
    const glm::dvec2 q = pixel(p);
    const int cx = int(std::lround(q.x)), cy = int(std::lround(q.y));
    for (int y = -r; y <= r; ++y)
      for (int x = -r; x <= r; ++x) put(cx + x, cy + y, c);
  }
  void line(glm::dvec2 a, glm::dvec2 b, int r, Rgb c) {
    const glm::dvec2 pa = pixel(a), pb = pixel(b);
    const int n =
        std::max(1, int(std::ceil(std::max(std::abs(pb.x - pa.x), std::abs(pb.y - pa.y)))));
    for (int k = 0; k <= n; ++k) {
      const glm::dvec2 q = pa + (pb - pa) * (double(k) / n);
      const int cx = int(std::lround(q.x)), cy = int(std::lround(q.y));
      for (int y = -r; y <= r; ++y)
        for (int x = -r; x <= r; ++x) put(cx + x, cy + y, c);
    }
  }
  /// Background: floor via `floor(cell index)`, obstacles, pedestals, outside.
  template <class Floor>
  void background(Floor&& floor) {
    std::vector<const Obstacle*> peds;
    for (const Obstacle& o : g.obstacles())
      if (o.kind == ObstacleKind::Pedestal) peds.push_back(&o);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const glm::dvec2 p = world(x, y);
        const auto c = g.cell_at(p);
        Rgb col = kOutside;
        if (c) {
          const int k = g.index(c->x, c->y);
          if (g.is_free_index(k)) {
            col = floor(k);
          } else if (g.obstacle_mask()[k]) {
            col = kWall;
            for (const Obstacle* o : peds)
              if (geo::inside_convex_grown(p, o->shape, 0.0)) col = kPedestal;
          }
        }
        put(x, y, col);
      }
  }
};

}  // namespace

Image<std::uint8_t> render_field(const DistanceField& field, int max_side) {
  const FloorGrid& g = field.grid();
  Canvas cv(g, max_side);
  cv.background([&](int k) -> Rgb {
    const double d = field.values()[k];
    if (!std::isfinite(d)) return kUnreached;
    const double lam = field.lambda(k % g.nx(), k / g.nx());
    const double t = det::pow(std::clamp(lam / (1.0 + d), 0.0, 1.0), kShadeGamma);
    Rgb c;
    for (int q = 0; q < 3; ++q)
      c[q] = std::uint8_t(std::lround(kFloor[q] + t * (kStrong[q] - kFloor[q])));
    return c;
  });
  const Polygon& s = field.source().shape;
  for (std::size_t k = 0; k < s.size(); ++k) cv.line(s[k], s[(k + 1) % s.size()], 1, kRed);
  cv.dot(field.source().stand, 2, kRed);
  return std::move(cv.img);
}

Image<std::uint8_t> render_tour(const MuseumFields& fields, std::span<const LeaderSample> tour,
                                int max_side) {
  const FloorGrid& g = fields.grid();
  Canvas cv(g, max_side);
  cv.background([](int) { return kFloor; });
  for (std::size_t i = 0; i < fields.exhibit_count(); ++i) {
    const auto c = id_colour(std::uint32_t(i + 1));
    const Polygon& s = fields.exhibit_field(i).source().shape;
    for (std::size_t k = 0; k < s.size(); ++k) cv.line(s[k], s[(k + 1) % s.size()], 1, c);
    cv.dot(fields.exhibit_field(i).source().stand, 4, c);
  }
  for (std::size_t k = 1; k < tour.size(); ++k) {
    const LeaderSample& s = tour[k];
    const Rgb c = s.dominant >= 0 ? id_colour(std::uint32_t(s.dominant + 1)) : Rgb{0, 0, 0};
    cv.line(tour[k - 1].position, s.position, 1, c);
  }
  if (!tour.empty()) cv.dot(tour.front().position, 4, Rgb{20, 180, 40});
  return std::move(cv.img);
}

std::string tour_csv(const FloorGrid& grid, std::span<const LeaderSample> tour) {
  std::string out = "t,x,y,dominant,mode\n";
  char buf[160];
  for (const LeaderSample& s : tour) {
    const char* mode = s.mode == LeaderMode::Visiting  ? "visiting"
                       : s.mode == LeaderMode::Exiting ? "exiting"
                                                       : "left";
    const std::string id = s.dominant >= 0 && std::size_t(s.dominant) < grid.exhibits().size()
                               ? grid.exhibits()[std::size_t(s.dominant)].id
                               : std::string();
    std::snprintf(buf, sizeof buf, "%.3f,%.4f,%.4f,%s,%s\n", s.t, s.position.x, s.position.y,
                  id.c_str(), mode);
    out += buf;
  }
  return out;
}

}  // namespace synmov::fields
