// Cells and portals: which rooms a camera can see and which rooms a static mesh belongs to
// (synmov/scene/cells.h). Conservative by construction; docs/lighting.md says why skipping what
// they call invisible changes no pixel.
#include "synmov/scene/cells.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "synmov/base/geometry2d.h"

namespace synmov {

namespace {

// Distance from the camera centre to the farthest corner of its near-plane rectangle, metres:
// the near plane reaches this far, so a camera closer than this to a wall face may see through.
double near_plane_reach(const Camera& cam) {
  const double hx = std::max(std::abs(0.0 - cam.cx), std::abs(double(cam.width) - cam.cx)) / cam.fx;
  const double hy =
      std::max(std::abs(0.0 - cam.cy), std::abs(double(cam.height) - cam.cy)) / cam.fy;
  return cam.near * std::sqrt(1.0 + hx * hx + hy * hy);
}

// True when every point lies outside one plane of the frustum (x >= -w, x <= w, y >= -w,
// y <= w, z >= 0; the far plane is at infinity).
bool outside_frustum(const glm::dmat4& M, const glm::dvec3* p, int n) {
  int outside = 0x1f;
  for (int i = 0; i < n; ++i) {
    const glm::dvec4 c = M * glm::dvec4(p[i], 1.0);
    int out = 0;
    if (c.x < -c.w) out |= 1;
    if (c.x > c.w) out |= 2;
    if (c.y < -c.w) out |= 4;
    if (c.y > c.w) out |= 8;
    if (c.z < 0.0) out |= 16;
    outside &= out;
  }
  return outside != 0;
}

// The room whose interior holds the camera with its whole near plane, or -1.
int camera_room(const Scene& scene, const Camera& cam) {
  const glm::dvec3 c = cam.centre();
  const double reach = near_plane_reach(cam);
  const FloorPlan& plan = scene.plan;
  if (!(c.z - reach > 0.0 && c.z + reach < plan.wall_height)) return -1;
  for (std::size_t r = 0; r < plan.rooms.size(); ++r) {
    const auto& poly = plan.rooms[r].polygon;
    if (!geo::point_in_polygon(glm::dvec2(c), poly)) continue;
    if (geo::distance_to_boundary(glm::dvec2(c), poly) > 0.5 * plan.wall_thickness + reach)
      return int(r);
    return -1;  // in the room but its near plane may reach through a wall
  }
  return -1;
}

}  // namespace

std::vector<std::vector<int>> static_mesh_rooms(const Scene& scene, const StaticGeometry& statics) {
  const FloorPlan& plan = scene.plan;
  const double grow = plan.wall_thickness + kCellMembershipSlack;
  std::vector<std::vector<int>> rooms(statics.meshes.size());
  for (std::size_t m = 0; m < statics.meshes.size(); ++m) {
    const Mesh& mesh = statics.meshes[m];
    if (mesh.positions.empty()) continue;
    glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-lo);
    for (const glm::vec3& p : mesh.positions) {
      lo = glm::min(lo, glm::dvec2(p));
      hi = glm::max(hi, glm::dvec2(p));
    }
    const std::vector<glm::dvec2> box{lo, {hi.x, lo.y}, hi, {lo.x, hi.y}};
    for (std::size_t r = 0; r < plan.rooms.size(); ++r) {
      const auto& poly = plan.rooms[r].polygon;
      bool in = false;
      for (const glm::dvec2& q : box) in = in || geo::point_in_polygon(q, poly);
      for (std::size_t i = 0; i < poly.size() && !in; ++i)
        in = geo::segment_convex_distance(poly[i], poly[(i + 1) % poly.size()], box) <= grow;
      if (in) rooms[m].push_back(int(r));
    }
  }
  return rooms;
}

std::vector<std::uint8_t> visible_rooms(const Scene& scene, const PlanLayout& layout,
                                        const Camera& camera) {
  const std::size_t n = scene.plan.rooms.size();
  const int start = camera_room(scene, camera);
  if (start < 0) return std::vector<std::uint8_t>(n, 1);
  std::vector<std::uint8_t> seen(n, 0);
  const glm::dmat4 M = camera.clip_from_world();
  // Portals that pass the frustum test, computed once per door.
  std::vector<std::uint8_t> portal_open(layout.doors.size(), 0);
  for (std::size_t d = 0; d < layout.doors.size(); ++d) {
    const DoorOpening& o = layout.doors[d];
    if (o.exterior || o.rooms.size() != 2) continue;
    const glm::dvec2 at = scene.plan.doors[d].at, h = o.u * (0.5 * o.width);
    const glm::dvec3 corners[4] = {{at - h, 0.0}, {at + h, 0.0}, {at + h, o.height},
                                   {at - h, o.height}};
    portal_open[d] = !outside_frustum(M, corners, 4);
  }
  // Breadth first from the camera's room; each room once, in increasing door order.
  std::vector<int> queue{start};
  seen[start] = 1;
  for (std::size_t k = 0; k < queue.size(); ++k) {
    const int r = queue[k];
    for (std::size_t d = 0; d < layout.doors.size(); ++d) {
      if (!portal_open[d]) continue;
      const auto& joined = layout.doors[d].rooms;
      if (joined[0] != r && joined[1] != r) continue;
      const int other = joined[0] == r ? joined[1] : joined[0];
      if (other < 0 || seen[other]) continue;
      seen[other] = 1;
      queue.push_back(other);
    }
  }
  return seen;
}

std::vector<std::uint8_t> static_meshes_seen(const std::vector<std::vector<int>>& mesh_rooms,
                                             const std::vector<std::uint8_t>& rooms_visible) {
  std::vector<std::uint8_t> drawn(mesh_rooms.size(), 0);
  for (std::size_t m = 0; m < mesh_rooms.size(); ++m) {
    if (mesh_rooms[m].empty()) drawn[m] = 1;
    for (int r : mesh_rooms[m])
      if (rooms_visible[r]) drawn[m] = 1;
  }
  return drawn;
}

}  // namespace synmov
