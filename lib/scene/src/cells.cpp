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

std::vector<std::vector<int>> mesh_rooms(const Scene& scene, std::span<const Mesh> meshes) {
  const FloorPlan& plan = scene.plan;
  const double grow = plan.wall_thickness + kCellMembershipSlack;
  std::vector<std::vector<int>> rooms(meshes.size());
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const Mesh& mesh = meshes[m];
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

namespace {

// A rectangle of normalised device coordinates, [x0, x1] x [y0, y1].
struct ScreenRect {
  double x0 = -1, y0 = -1, x1 = 1, y1 = 1;
  bool empty() const { return !(x0 <= x1 && y0 <= y1); }
  ScreenRect cut(const ScreenRect& o) const {
    return {std::max(x0, o.x0), std::max(y0, o.y0), std::min(x1, o.x1), std::min(y1, o.y1)};
  }
};

// Widening of a projected door rectangle (NDC units): keeps the test conservative against the
// rounding of the projection.
constexpr double kPortalRectSlack = 1e-6;
// Portal paths explored before giving up and calling every room visible (a plan with many
// doors in loops could make the path search exponential).
constexpr int kMaxPortalSteps = 100000;

// The screen rectangle the door covers: the box of its projected corners, clipped to the
// screen; the whole screen when a corner is behind the camera (its projection would flip).
ScreenRect door_rect(const glm::dmat4& M, const glm::dvec3* corners) {
  ScreenRect r{INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (int i = 0; i < 4; ++i) {
    const glm::dvec4 c = M * glm::dvec4(corners[i], 1.0);
    if (!(c.w > 0.0)) return ScreenRect{};
    r.x0 = std::min(r.x0, c.x / c.w);
    r.x1 = std::max(r.x1, c.x / c.w);
    r.y0 = std::min(r.y0, c.y / c.w);
    r.y1 = std::max(r.y1, c.y / c.w);
  }
  r = {r.x0 - kPortalRectSlack, r.y0 - kPortalRectSlack, r.x1 + kPortalRectSlack,
       r.y1 + kPortalRectSlack};
  return r.cut(ScreenRect{});
}

struct PortalWalk {
  const PlanLayout& layout;
  const std::vector<std::uint8_t>& open;
  const std::vector<ScreenRect>& rects;
  std::vector<std::uint8_t>& seen;
  std::vector<std::uint8_t> on_path;
  int steps = 0;

  // Every room reached through a chain of doors whose screen rectangles still overlap: a line
  // of sight into a room passes through each door on its way, so its pixel lies in all of
  // their rectangles. False when the step budget ran out.
  bool walk(int room, const ScreenRect& through) {
    if (++steps > kMaxPortalSteps) return false;
    seen[room] = 1;
    on_path[room] = 1;
    for (std::size_t d = 0; d < layout.doors.size(); ++d) {
      if (!open[d]) continue;
      const auto& joined = layout.doors[d].rooms;
      if (joined[0] != room && joined[1] != room) continue;
      const int other = joined[0] == room ? joined[1] : joined[0];
      if (other < 0 || on_path[other]) continue;
      const ScreenRect next = through.cut(rects[d]);
      if (next.empty()) continue;
      if (!walk(other, next)) return false;
    }
    on_path[room] = 0;
    return true;
  }
};

}  // namespace

std::vector<std::uint8_t> visible_rooms(const Scene& scene, const PlanLayout& layout,
                                        const Camera& camera) {
  const std::size_t n = scene.plan.rooms.size();
  const int start = camera_room(scene, camera);
  if (start < 0) return std::vector<std::uint8_t>(n, 1);
  std::vector<std::uint8_t> seen(n, 0);
  const glm::dmat4 M = camera.clip_from_world();
  // Portals that pass the frustum test, and their screen rectangles, once per door.
  std::vector<std::uint8_t> portal_open(layout.doors.size(), 0);
  std::vector<ScreenRect> rects(layout.doors.size());
  for (std::size_t d = 0; d < layout.doors.size(); ++d) {
    const DoorOpening& o = layout.doors[d];
    if (o.exterior || o.rooms.size() != 2) continue;
    const glm::dvec2 at = scene.plan.doors[d].at, h = o.u * (0.5 * o.width);
    const glm::dvec3 corners[4] = {
        {at - h, 0.0}, {at + h, 0.0}, {at + h, o.height}, {at - h, o.height}};
    portal_open[d] = !points_outside_frustum(M, corners, 4);
    if (portal_open[d]) rects[d] = door_rect(M, corners);
  }
  PortalWalk w{layout, portal_open, rects, seen, std::vector<std::uint8_t>(n, 0)};
  if (!w.walk(start, ScreenRect{})) return std::vector<std::uint8_t>(n, 1);
  return seen;
}

std::vector<std::uint8_t> meshes_seen(const std::vector<std::vector<int>>& mesh_rooms,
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
