// The static world of a scene as triangle meshes: floors and ceilings (ear clipping), walls as
// boxes centred on the shared wall pieces with door gaps and lintels, pedestals, and paintings
// with procedural textures. Flat shaded: every planar face has its own vertices.
#include <algorithm>
#include <cmath>

#include "scene_internal.h"
#include "synmov/base/geometry2d.h"
#include "synmov/scene/plan_layout.h"

namespace synmov {

using namespace scene_detail;

namespace {

constexpr int kPaintingTexWidth = 64, kPaintingTexHeight = 48;  // texels
// Exterior faces of walls that border no room.
constexpr glm::vec3 kExteriorWallAlbedo{0.5f, 0.5f, 0.5f};

class MeshBuilder {
 public:
  Mesh mesh;

  // Adds a planar quad p0..p3, counter-clockwise seen from the side `n` points to.
  void quad(const glm::dvec3 (&p)[4], const glm::dvec3& n, const glm::dvec2* uv = nullptr) {
    SYNMOV_INVARIANT(glm::dot(glm::cross(p[1] - p[0], p[2] - p[0]), n) > 0.0,
                     "quad_counter_clockwise_from_outside");
    const std::uint32_t base = std::uint32_t(mesh.positions.size());
    for (int i = 0; i < 4; ++i) {
      mesh.positions.push_back(glm::vec3(p[i]));
      mesh.normals.push_back(glm::vec3(n));
      if (uv) mesh.uvs.push_back(glm::vec2(uv[i]));
    }
    for (std::uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) mesh.indices.push_back(base + k);
  }
  void triangle(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                const glm::dvec3& n) {
    SYNMOV_INVARIANT(glm::dot(glm::cross(b - a, c - a), n) > 0.0,
                     "triangle_counter_clockwise_from_outside");
    const std::uint32_t base = std::uint32_t(mesh.positions.size());
    for (const glm::dvec3* p : {&a, &b, &c}) {
      mesh.positions.push_back(glm::vec3(*p));
      mesh.normals.push_back(glm::vec3(n));
    }
    for (std::uint32_t k : {0u, 1u, 2u}) mesh.indices.push_back(base + k);
  }
};

// Emits a vertical prism over a convex counter-clockwise footprint (x-y, metres) from z0 to
// z1: one quad per side, then bottom and top as fans. sink(face) picks the mesh for each face:
// faces 0..n-1 are the sides (side k runs from corner k to k+1), n the bottom, n+1 the top.
// side_uv(k), when it returns non-null, gives texture coordinates for side k's four corners
// (bottom k, bottom k+1, top k+1, top k). A box is 12 triangles.
// Emits a vertical prism over a convex counter-clockwise footprint (x-y, metres) from z0 to
// z1: one quad per side, then bottom and top as fans. sink(face) picks the mesh for each face:
// faces 0..n-1 are the sides (side k runs from corner k to k+1), n the bottom, n+1 the top.
// side_uv(k), when it returns non-null, gives texture coordinates for side k's four corners
// (bottom k, bottom k+1, top k+1, top k). side_top(k) is the height side k reaches (z1 for a
// closed prism; less where another solid continues the surface, <= z0 to leave it out). A box
// is 12 triangles.
template <class Sink, class SideUv, class SideTop>
void emit_prism(const std::vector<glm::dvec2>& f, double z0, double z1, Sink&& sink,
                SideUv&& side_uv, SideTop&& side_top) {
  const std::size_t n = f.size();
  for (std::size_t k = 0; k < n; ++k) {
    const double top = std::min(z1, double(side_top(k)));
    if (!(top > z0)) continue;
    const glm::dvec2 p = f[k], q = f[(k + 1) % n];
    const glm::dvec2 e = glm::normalize(q - p);
    const glm::dvec3 normal(e.y, -e.x, 0.0);  // outward for a counter-clockwise footprint
    const glm::dvec3 c[4] = {{p, z0}, {q, z0}, {q, top}, {p, top}};
    sink(int(k)).quad(c, normal, side_uv(k));
  }
  for (int top = 0; top < 2; ++top) {
    MeshBuilder& m = sink(int(n) + top);
    const double z = top ? z1 : z0;
    for (std::size_t k = 1; k + 1 < n; ++k) {
      // Fan from corner 0; the bottom is wound the other way so it faces -z.
      const glm::dvec3 a(f[0], z), b(f[top ? k : k + 1], z), c(f[top ? k + 1 : k], z);
      m.triangle(a, b, c, glm::dvec3(0, 0, top ? 1.0 : -1.0));
    }
  }
}

template <class Sink>
void emit_prism(const std::vector<glm::dvec2>& f, double z0, double z1, Sink&& sink) {
  emit_prism(
      f, z0, z1, sink, [](std::size_t) -> const glm::dvec2* { return nullptr; },
      [z1](std::size_t) { return z1; });
}

// Procedural painting: a background and 3 to 8 coloured rectangles and discs, a pure function
// of (scene seed, exhibit id).
Image<std::uint8_t> painting_texture(std::uint64_t seed, const std::string& id) {
  RandomStream rs(seed, fnv1a(id), StreamPurpose::PaintingTexture);
  auto byte = [&] { return std::uint8_t(rs.next_u64() >> 56); };
  Image<std::uint8_t> img(kPaintingTexWidth, kPaintingTexHeight, 3);
  const std::uint8_t bg[3] = {byte(), byte(), byte()};
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = bg[c];
  const int shapes = 3 + int(rs.next_u64() % 6);
  for (int s = 0; s < shapes; ++s) {
    const bool disc = (rs.next_u64() & 1) != 0;
    const double cx = rs.uniform(0, img.width), cy = rs.uniform(0, img.height);
    const double rx = rs.uniform(3, 20), ry = disc ? rx : rs.uniform(3, 16);
    const std::uint8_t col[3] = {byte(), byte(), byte()};
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
        const bool in =
            disc ? dx * dx + dy * dy < rx * rx : std::fabs(dx) < rx && std::fabs(dy) < ry;
        if (in)
          for (int c = 0; c < 3; ++c) img.at(x, y, c) = col[c];
      }
  }
  return img;
}

class Builder {
 public:
  explicit Builder(const Scene& s) : s_(s), plan_(s.plan) {}

  StaticGeometry run() {
    for (const Room& r : plan_.rooms) {
      floor_mat_.push_back(material(r.floor_albedo));
      wall_mat_.push_back(material(r.wall_albedo));
      ceiling_mat_.push_back(material(r.ceiling_albedo));
    }
    for (const Room& r : plan_.rooms) add_floor_and_ceiling(r, &r - plan_.rooms.data());
    const PlanLayout layout = plan_layout(s_);
    for (std::size_t n = 0; n < layout.walls.size(); ++n) add_wall(layout.walls[n], n, layout);
    for (std::size_t k = 0; k < layout.pillars.size(); ++k)
      add_pillar(layout.pillars[k], k, layout.walls);
    std::size_t next_pedestal = 0;
    for (const Exhibit& e : s_.exhibits)
      add_exhibit(e,
                  e.kind == ExhibitKind::Pedestal ? &layout.pedestals[next_pedestal++] : nullptr);
    return std::move(g_);
  }

 private:
  const Scene& s_;
  const FloorPlan& plan_;
  StaticGeometry g_;
  std::vector<int> floor_mat_, wall_mat_, ceiling_mat_;
  int exterior_mat_ = -1;
  std::uint32_t next_id_ = 1;

  int material(const glm::vec3& albedo, int texture = -1) {
    g_.materials.push_back({albedo, texture});
    return int(g_.materials.size()) - 1;
  }
  std::uint16_t object(const std::string& name) {
    if (next_id_ > 0xffffu)
      throw SceneError(s_.source, "", "the scene needs more than 65535 static object ids");
    g_.object_names[std::uint16_t(next_id_)] = name;
    return std::uint16_t(next_id_++);
  }
  void push(MeshBuilder& b, const std::string& name, int mat, std::uint16_t id) {
    if (b.mesh.indices.empty()) return;
    b.mesh.name = name;
    b.mesh.material = mat;
    b.mesh.object_id = id;
    g_.meshes.push_back(std::move(b.mesh));
  }

  void add_floor_and_ceiling(const Room& r, std::ptrdiff_t ri) {
    const auto tris = triangulate(r.polygon);
    const float H = float(plan_.wall_height);
    for (int ceiling = 0; ceiling < 2; ++ceiling) {
      const std::string name = "room/" + r.id + (ceiling ? "/ceiling" : "/floor");
      const std::uint16_t id = object(name);
      Mesh m;
      m.name = name;
      m.object_id = id;
      m.material = ceiling ? ceiling_mat_[ri] : floor_mat_[ri];
      // One planar face: vertices shared, uv = world x-y in metres.
      for (const glm::dvec2& p : r.polygon) {
        m.positions.push_back(glm::vec3(float(p.x), float(p.y), ceiling ? H : 0.0f));
        m.normals.push_back(glm::vec3(0.0f, 0.0f, ceiling ? -1.0f : 1.0f));
        m.uvs.push_back(glm::vec2(p));
      }
      for (const auto& t : tris) {
        // Floor triangles are counter-clockwise from above (+z); the ceiling faces down.
        m.indices.push_back(t[0]);
        m.indices.push_back(ceiling ? t[2] : t[1]);
        m.indices.push_back(ceiling ? t[1] : t[2]);
      }
      g_.meshes.push_back(std::move(m));
    }
  }

  int wall_material(int room) {
    if (room >= 0) return wall_mat_[room];
    if (exterior_mat_ < 0) exterior_mat_ = material(kExteriorWallAlbedo);
    return exterior_mat_;
  }

  void add_wall(const WallPiece& w, std::size_t n, const PlanLayout& layout) {
    const double t = plan_.wall_thickness, H = plan_.wall_height;
    const glm::dvec2 d = w.b - w.a;
    const glm::dvec2 u = d / glm::length(d), left(-u.y, u.x);
    const int left_mat = wall_material(w.left_room), right_mat = wall_material(w.right_room);
    MeshBuilder left_faces, right_faces, other_faces;
    // Footprint sides: 0 runs along the right face (-n), 2 back along the left face (+n).
    auto sink = [&](int face) -> MeshBuilder& {
      return face == 2 ? left_faces : face == 0 ? right_faces : other_faces;
    };
    // One solid of the piece between along-wall positions [s0l, s1l] on the left face and
    // [s0r, s1r] on the right (they differ only at mitred or junction ends). Its end faces
    // (sides 3 at s0 and 1 at s1) reach only top0 / top1: above a door the lintel continues
    // the wall, and the faces between jamb and lintel would be hidden doubles.
    auto solid = [&](double s0l, double s0r, double s1l, double s1r, double z0, double z1,
                     double top0, double top1) {
      if (!(s1l > s0l && s1r > s0r && z1 > z0)) return;
      const std::vector<glm::dvec2> f = {
          w.a + s0r * u - 0.5 * t * left, w.a + s1r * u - 0.5 * t * left,
          w.a + s1l * u + 0.5 * t * left, w.a + s0l * u + 0.5 * t * left};
      emit_prism(
          f, z0, z1, sink, [](std::size_t) -> const glm::dvec2* { return nullptr; },
          [&](std::size_t k) { return k == 1   ? top1
                                      : k == 3 ? top0
                                               : z1; });
    };
    double cur_l = w.a_left, cur_r = w.a_right, cur_top = H;
    for (int di : w.doors) {
      const DoorOpening& door = layout.doors[di];
      const double lo = door.along - 0.5 * door.width, hi = door.along + 0.5 * door.width;
      // Jamb to jamb is the opening [lo, hi]; the lintel above it has no end faces (the jambs'
      // faces continue there). No lintel when the door is as tall as the wall.
      solid(cur_l, cur_r, lo, lo, 0.0, H, cur_top, door.height);
      solid(lo, lo, hi, hi, door.height, H, 0.0, 0.0);
      cur_l = std::max(cur_l, hi), cur_r = std::max(cur_r, hi), cur_top = door.height;
    }
    solid(cur_l, cur_r, w.b_left, w.b_right, 0.0, H, cur_top, H);
    const std::string name = "wall/" + std::to_string(n);
    const std::uint16_t id = object(name);
    push(left_faces, name, left_mat, id);
    push(right_faces, name, right_mat, id);
    push(other_faces, name, w.left_room >= 0 ? left_mat : right_mat, id);
  }

  void add_pillar(const glm::dvec2& c, std::size_t k, const std::vector<WallPiece>& pieces) {
    int room = -1;
    for (const WallPiece& w : pieces)
      if (room < 0 && (w.a == c || w.b == c)) room = w.left_room >= 0 ? w.left_room : w.right_room;
    const std::string name = "wall/junction/" + std::to_string(k);
    MeshBuilder mb;
    emit_prism(pillar_polygon(c, plan_.wall_thickness), 0.0, plan_.wall_height,
               [&](int) -> MeshBuilder& { return mb; });
    push(mb, name, wall_material(room), object(name));
  }

  // `footprint` is the pedestal's footprint from the plan layout (null for a painting).
  void add_exhibit(const Exhibit& e, const PedestalFootprint* footprint) {
    const std::string name = "exhibit/" + e.id;
    const std::uint16_t id = object(name);
    int room = 0;
    for (std::size_t i = 0; i < plan_.rooms.size(); ++i)
      if (plan_.rooms[i].id == e.room) room = int(i);
    if (e.kind == ExhibitKind::Pedestal) {
      MeshBuilder mb;
      emit_prism(footprint->corners, 0.0, e.height, [&](int) -> MeshBuilder& { return mb; });
      push(mb, name, material(e.albedo), id);
      return;
    }
    // Painting: on the first edge of its room through `at` that it fits (the rule validation
    // used), on the wall face inside the room, standing kPaintingThickness off it.
    const auto& poly = plan_.rooms[room].polygon;
    glm::dvec2 a{0.0}, b{1.0, 0.0};
    for (std::size_t k = 0; k < poly.size(); ++k)
      if (painting_fits(e, poly, k, plan_.wall_thickness)) {
        a = poly[k], b = poly[(k + 1) % poly.size()];
        break;
      }
    const glm::dvec2 u = glm::normalize(b - a);  // the room is left of a->b
    const double half_t = 0.5 * plan_.wall_thickness;
    const auto f = geo::box(a + u * geo::along(e.at, a, b), u, -0.5 * e.size.x, 0.5 * e.size.x,
                            half_t, half_t + kPaintingThickness);
    MeshBuilder frame, canvas;
    // Side 2 faces into the room. Its corners run from +w/2 to -w/2 along u, which is left to
    // right for a viewer facing the wall; v = 0 at the top (texture row 0).
    static const glm::dvec2 kCanvasUv[4] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
    const double z1 = e.height + 0.5 * e.size.y;
    emit_prism(
        f, e.height - 0.5 * e.size.y, z1,
        [&](int face) -> MeshBuilder& { return face == 2 ? canvas : frame; },
        [&](std::size_t k) -> const glm::dvec2* { return k == 2 ? kCanvasUv : nullptr; },
        [z1](std::size_t) { return z1; });
    g_.textures.push_back(painting_texture(s_.seed, e.id));
    const int tex = int(g_.textures.size()) - 1;
    push(frame, name, material(e.albedo), id);
    push(canvas, name + "/canvas", material(glm::vec3(1.0f), tex), id);
  }
};

}  // namespace

StaticGeometry build_static_geometry(const Scene& scene) {
  // Scenes may be assembled in code, so validate (and orient) a copy first: the builder relies
  // on counter-clockwise, simple, non-overlapping rooms and doors on walls.
  Scene s = scene;
  validate_scene(s);
  return Builder(s).run();
}

}  // namespace synmov
