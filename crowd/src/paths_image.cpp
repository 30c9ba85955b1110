// Top-down picture of the paths over the floor plan.
#include <algorithm>
#include <cmath>

#include "synmov/base/geometry2d.h"
#include "synmov/crowd.h"

namespace synmov::crowd {

namespace {
// Margin around the rooms' bounding box, m; longest side of the picture, pixels.
constexpr double kMargin = 0.5;
constexpr int kMaxSide = 4096;
}  // namespace

Image<std::uint8_t> draw_paths(const Scene& scene, const ObstacleMap& obstacles,
                               const std::vector<std::vector<glm::dvec2>>& paths,
                               const std::vector<std::uint32_t>& ids, double ppm) {
  if (!(ppm > 0) || !std::isfinite(ppm))
    throw Error("crowd: draw_paths: pixels per metre must be > 0");
  glm::dvec2 lo(1e300), hi(-1e300);
  for (const Room& r : scene.plan.rooms)
    for (const auto& p : r.polygon) lo = glm::min(lo, p), hi = glm::max(hi, p);
  for (const auto& path : paths)
    for (const auto& p : path) lo = glm::min(lo, p), hi = glm::max(hi, p);
  if (!(lo.x <= hi.x)) lo = glm::dvec2(-1), hi = glm::dvec2(1);
  lo -= glm::dvec2(kMargin);
  hi += glm::dvec2(kMargin);
  ppm = std::min(ppm, kMaxSide / std::max(hi.x - lo.x, hi.y - lo.y));
  const int W = std::max(1, int(std::ceil((hi.x - lo.x) * ppm)));
  const int H = std::max(1, int(std::ceil((hi.y - lo.y) * ppm)));
  Image<std::uint8_t> img(W, H, 3, 200);
  auto world = [&](int x, int y) {
    return glm::dvec2(lo.x + (x + 0.5) / ppm, hi.y - (y + 0.5) / ppm);
  };
  std::vector<int> cand;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const glm::dvec2 p = world(x, y);
      bool in_room = false;
      for (const Room& r : scene.plan.rooms) {
        bool in = false;
        const auto& q = r.polygon;
        for (std::size_t i = 0, j = q.size() - 1; i < q.size(); j = i++)
          if ((q[i].y > p.y) != (q[j].y > p.y) &&
              p.x < (q[j].x - q[i].x) * (p.y - q[i].y) / (q[j].y - q[i].y) + q[i].x)
            in = !in;
        in_room = in_room || in;
      }
      std::uint8_t c = in_room ? 250 : 200;
      obstacles.query(p, p, cand);
      for (int i : cand)
        if (geo::inside_convex(p, obstacles.obstacles()[std::size_t(i)].polygon)) c = 60;
      for (int ch = 0; ch < 3; ++ch) img.at(x, y, ch) = c;
    }
  for (std::size_t k = 0; k < paths.size(); ++k) {
    const auto col = id_colour(k < ids.size() ? ids[k] : std::uint32_t(k + 1));
    const auto& path = paths[k];
    for (std::size_t s = 0; s + 1 < path.size(); ++s) {
      const glm::dvec2 a = path[s], b = path[s + 1];
      const int n = std::max(1, int(std::ceil(geo::length(b - a) * ppm * 2)));
      for (int t = 0; t <= n; ++t) {
        const glm::dvec2 p = a + (b - a) * (double(t) / n);
        const int x = int(std::floor((p.x - lo.x) * ppm)), y = int(std::floor((hi.y - p.y) * ppm));
        if (x < 0 || y < 0 || x >= W || y >= H) continue;
        for (int ch = 0; ch < 3; ++ch) img.at(x, y, ch) = col[std::size_t(ch)];
      }
    }
  }
  return img;
}

}  // namespace synmov::crowd
