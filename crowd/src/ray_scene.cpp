// The crowd's ray scene when no StaticGeometry is given: the obstacle polygons as vertical
// prisms. RayScene itself lives in rays/ (synmov/rays.h).
#include <vector>

#include "synmov/crowd.h"

namespace synmov::crowd {

RayScene obstacle_ray_scene(const ObstacleMap& obstacles, double height) {
  std::vector<glm::dvec3> v;
  for (const Obstacle& o : obstacles.obstacles()) {
    const auto& p = o.polygon;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const glm::dvec2 a = p[i], b = p[(i + 1) % p.size()];
      // Outward quad of edge a->b (counter-clockwise polygon: outside is to the right).
      const glm::dvec3 a0(a, 0.0), b0(b, 0.0), a1(a, height), b1(b, height);
      v.insert(v.end(), {a0, b0, b1, a0, b1, a1});
    }
  }
  return RayScene(std::move(v));
}

}  // namespace synmov::crowd
