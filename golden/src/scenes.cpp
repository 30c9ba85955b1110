#include "scenes.h"

#include <cctype>
#include <cmath>
#include <numbers>

namespace synmov::golden {

namespace {

// A frame of `world` as `synmov render` makes it (draw list, shadow volumes) from `camera`.
std::unique_ptr<GoldenScene> world_frame_scene(const std::shared_ptr<World>& world,
                                               const FrameContent& content, const Camera& camera,
                                               std::string name, std::string description) {
  auto s = std::make_unique<GoldenScene>();
  s->name = std::move(name);
  s->description = std::move(description);
  s->scene = world->scene();
  s->dynamic = content.dynamic;
  s->dynamic_materials = content.dynamic_materials;
  s->camera = camera;
  s->list = world->draw_list(content, s->camera);
  s->shadows = std::make_unique<ShadowVolumes>(world->shadow_volumes(content, s->list, s->camera));
  s->list.shadows = s->shadows.get();
  s->world = world;
  return s;
}

constexpr double kPi = std::numbers::pi;

// Builds meshes into a StaticGeometry; every triangle is counter-clockwise seen from the side
// its normal points to, as lib's Mesh requires.
class Builder {
 public:
  explicit Builder(StaticGeometry& g) : g_(g) {}

  int material(glm::vec3 albedo, int texture = -1) {
    g_.materials.push_back({albedo, texture});
    return int(g_.materials.size()) - 1;
  }
  int texture(Image<std::uint8_t> img) {
    g_.textures.push_back(std::move(img));
    return int(g_.textures.size()) - 1;
  }

  /// A mesh of its own (one draw batch) with one flat triangle.
  void triangle(const std::string& name, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, int mat,
                std::uint16_t object, std::uint16_t instance = 0) {
    Mesh m = begin(name, mat, object, instance);
    glm::dvec3 n = glm::cross(b - a, c - a);
    const double len = glm::length(n);
    n = len > 0 ? n / len : glm::dvec3(0, 0, 1);  // degenerate: any unit normal
    for (const glm::dvec3& p : {a, b, c}) push(m, p, n, glm::dvec2(p.x, p.y));
    m.indices = {0, 1, 2};
    end(std::move(m));
  }

  /// Planar grid origin + i/nu * u + j/nv * v, normal cross(u, v); uv from 0 to uv_scale.
  /// With per_triangle_ids each triangle is its own batch with ids first_object, +1, ...
  std::uint16_t grid(const std::string& name, glm::dvec3 origin, glm::dvec3 u, glm::dvec3 v, int nu,
                     int nv, int mat, std::uint16_t first_object, bool per_triangle_ids,
                     glm::dvec2 uv_scale = {1, 1}) {
    const glm::dvec3 n = glm::normalize(glm::cross(u, v));
    auto P = [&](int i, int j) { return origin + (double(i) / nu) * u + (double(j) / nv) * v; };
    auto UV = [&](int i, int j) { return glm::dvec2(double(i) / nu, double(j) / nv) * uv_scale; };
    std::uint16_t id = first_object;
    if (per_triangle_ids) {
      for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
          const int tri[2][3][2] = {{{i, j}, {i + 1, j}, {i + 1, j + 1}},
                                    {{i, j}, {i + 1, j + 1}, {i, j + 1}}};
          for (const auto& t : tri) {
            Mesh m = begin(name + "/" + std::to_string(id), mat, id, 0);
            for (const auto& ij : t) push(m, P(ij[0], ij[1]), n, UV(ij[0], ij[1]));
            m.indices = {0, 1, 2};
            end(std::move(m));
            ++id;
          }
        }
      return id;
    }
    Mesh m = begin(name, mat, first_object, 0);
    for (int j = 0; j <= nv; ++j)
      for (int i = 0; i <= nu; ++i) push(m, P(i, j), n, UV(i, j));
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const std::uint32_t a = j * (nu + 1) + i, b = a + 1, c = a + nu + 2, d = a + nu + 1;
        m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
      }
    end(std::move(m));
    return std::uint16_t(first_object + 1);
  }

  /// Box standing on z = bottom, footprint 2 hx x 2 hy rotated by yaw, height h, each face a
  /// sub x sub grid; one batch.
  void box(const std::string& name, glm::dvec2 centre, double hx, double hy, double bottom,
           double h, double yaw, int sub, int mat, std::uint16_t object,
           std::uint16_t instance = 0) {
    const glm::dvec3 ex{std::cos(yaw) * hx, std::sin(yaw) * hx, 0};
    const glm::dvec3 ey{-std::sin(yaw) * hy, std::cos(yaw) * hy, 0};
    const glm::dvec3 ez{0, 0, h / 2};
    const glm::dvec3 c{centre.x, centre.y, bottom + h / 2};
    // (normal axis, u, v) with u x v along the outward normal.
    const glm::dvec3 faces[6][3] = {{ex, ey, ez},  {-ex, ez, ey}, {ey, ez, ex},
                                    {-ey, ex, ez}, {ez, ex, ey},  {-ez, ey, ex}};
    Mesh m = begin(name, mat, object, instance);
    for (const auto& f : faces) {
      const glm::dvec3 n = glm::normalize(f[0]);
      const std::uint32_t base = std::uint32_t(m.positions.size());
      for (int j = 0; j <= sub; ++j)
        for (int i = 0; i <= sub; ++i) {
          const double a = 2.0 * i / sub - 1.0, b = 2.0 * j / sub - 1.0;
          push(m, c + f[0] + a * f[1] + b * f[2], n, glm::dvec2(i, j) / double(sub));
        }
      for (int j = 0; j < sub; ++j)
        for (int i = 0; i < sub; ++i) {
          const std::uint32_t p = base + j * (sub + 1) + i, q = p + 1, r = p + sub + 2,
                              s = p + sub + 1;
          m.indices.insert(m.indices.end(), {p, q, r, p, r, s});
        }
    }
    end(std::move(m));
  }

 private:
  Mesh begin(const std::string& name, int mat, std::uint16_t object, std::uint16_t instance) {
    Mesh m;
    m.name = name;
    m.material = mat;
    m.object_id = object;
    m.instance_id = instance;
    return m;
  }
  static void push(Mesh& m, glm::dvec3 p, glm::dvec3 n, glm::dvec2 uv) {
    m.positions.push_back(glm::vec3(p));
    m.normals.push_back(glm::vec3(n));
    m.uvs.push_back(glm::vec2(uv));
  }
  void end(Mesh m) {
    if (m.object_id != 0 && !g_.object_names.count(m.object_id))
      g_.object_names[m.object_id] = m.name;
    g_.meshes.push_back(std::move(m));
  }
  StaticGeometry& g_;
};

Image<std::uint8_t> checker(int w, int h, int cell, std::array<std::uint8_t, 3> a,
                            std::array<std::uint8_t, 3> b) {
  Image<std::uint8_t> img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = ((x / cell + y / cell) % 2 ? a : b)[c];
  return img;
}

Image<std::uint8_t> noise(int w, int h, std::uint64_t seed) {
  Image<std::uint8_t> img(w, h, 3);
  RandomStream rs(seed, 77, 0);
  for (auto& p : img.pixels) p = std::uint8_t(rs.next_u64() >> 56);
  return img;
}

// Random vectors drawn in a fixed order: the components of glm::dvec3(rs.normal(), ...) would be
// drawn in the compiler's argument evaluation order, which differs between g++ and clang++
// (caught by the golden_clang check). Every draw is its own statement.
glm::dvec3 normal3(RandomStream& rs) {
  const double x = rs.normal();
  const double y = rs.normal();
  const double z = rs.normal();
  return {x, y, z};
}
glm::dvec3 uniform3(RandomStream& rs, double lo, double hi) {
  const double x = rs.uniform(lo, hi);
  const double y = rs.uniform(lo, hi);
  const double z = rs.uniform(lo, hi);
  return {x, y, z};
}

Camera make_camera(int w, int h, double hfov_deg, glm::dvec3 eye, glm::dvec3 target,
                   double near = 0.05) {
  Camera c;
  c.id = "golden";
  c.width = w;
  c.height = h;
  c.fx = c.fy = (w / 2.0) / std::tan(hfov_deg * kPi / 360.0);
  c.cx = (w - 1) / 2.0;
  c.cy = (h - 1) / 2.0;
  c.near = near;
  c.look_at(eye, target);
  return c;
}

std::unique_ptr<GoldenScene> start(const std::string& name, const std::string& description) {
  auto s = std::make_unique<GoldenScene>();
  s->name = name;
  s->description = description;
  s->scene.name = name;
  s->scene.source = "<golden " + name + ">";
  s->scene.ambient = glm::vec3(0.08f);
  return s;
}

void light(GoldenScene& s, glm::dvec3 at, glm::vec3 intensity, float quadratic = 0.1f) {
  PointLight l;
  l.id = "light" + std::to_string(s.scene.lights.size());
  l.position = at;
  l.intensity = intensity;
  l.constant = 1.0f;
  l.linear = 0.05f;
  l.quadratic = quadratic;
  s.scene.lights.push_back(l);
}

void finish(GoldenScene& s) {
  s.scene.cameras = {s.camera};
  s.list = make_draw_list(s.scene, s.statics, s.dynamic, s.dynamic_materials, s.camera);
}

// Triangle grids with a distinct id per triangle: every pixel on a shared edge must belong to
// exactly one triangle, the same one in both backends (fill rule).
std::unique_ptr<GoldenScene> shared_edges() {
  auto s = start("shared_edges", "tilted floor and wall grids, one id per triangle (fill rule)");
  Builder b(s->statics);
  const int m = b.material({0.7f, 0.6f, 0.5f});
  std::uint16_t id = 1;
  id = b.grid("floor", {-2, -2, 0}, {4, 0, 0}, {0, 4, 0}, 12, 9, m, id, true);
  id = b.grid("wall", {-2, 2, 0}, {4, 0, 0}, {0, 0, 2.5}, 10, 7, m, id, true);
  b.grid("side", {2, 2, 0}, {0, -4, 0}, {0, 0, 2.5}, 7, 5, m, id, true);
  s->camera = make_camera(192, 144, 70, {-3.1, -3.7, 2.3}, {0.3, 0.7, 0.6});
  light(*s, {0, 0, 2.2}, glm::vec3(3.0f));
  finish(*s);
  return s;
}

// Fans: many triangles meeting in one vertex, once exactly on a pixel centre and once at an
// arbitrary sub-pixel position.
std::unique_ptr<GoldenScene> fans() {
  auto s = start("fans", "two 96-triangle fans, one centred on a pixel centre");
  Builder b(s->statics);
  const int m = b.material({0.5f, 0.7f, 0.6f});
  // Camera at the origin looking along +y (world), image 161 x 121 so the optical axis hits
  // the centre of pixel (80, 60).
  s->camera = make_camera(161, 121, 60, {0, 0, 1.5}, {0, 10, 1.5});
  std::uint16_t id = 1;
  const glm::dvec3 centres[2] = {{0, 4, 1.5}, {1.3137, 4, 1.0713}};
  const double radii[2] = {1.6, 0.9};
  for (int f = 0; f < 2; ++f) {
    const int n = 96;
    for (int i = 0; i < n; ++i) {
      const double a0 = 2 * kPi * i / n, a1 = 2 * kPi * (i + 1) / n;
      const glm::dvec3 p0 = centres[f] + radii[f] * glm::dvec3(std::cos(a0), 0, std::sin(a0));
      const glm::dvec3 p1 = centres[f] + radii[f] * glm::dvec3(std::cos(a1), 0, std::sin(a1));
      // Seen from the camera (-y side), (centre, p1, p0) is counter-clockwise: normal -y.
      b.triangle("fan" + std::to_string(f), centres[f], p1, p0, m, id++);
    }
  }
  light(*s, {0.5, 1, 2.5}, glm::vec3(2.0f));
  finish(*s);
  return s;
}

// Slivers and degenerate triangles: widths from far below a pixel to a few pixels, zero-area
// and repeated-vertex triangles (they must cover nothing in both backends).
std::unique_ptr<GoldenScene> slivers() {
  auto s = start("slivers", "thin, degenerate and repeated-vertex triangles");
  Builder b(s->statics);
  const int m = b.material({0.8f, 0.8f, 0.7f});
  s->camera = make_camera(192, 144, 60, {0, -5, 1.5}, {0, 0, 1.5});
  RandomStream rs(20261214, 1, 0);
  std::uint16_t id = 1;
  for (int i = 0; i < 120; ++i) {
    const glm::dvec3 c{rs.uniform(-2.2, 2.2), rs.uniform(-0.5, 0.5), rs.uniform(0.3, 2.7)};
    const double ang = rs.uniform(0, 2 * kPi), len = rs.uniform(0.3, 3.0);
    const double width = std::pow(10.0, rs.uniform(-5, -1.5));  // metres, ~0.0002 to 0.9 px
    const glm::dvec3 d{std::cos(ang), 0, std::sin(ang)}, side{-std::sin(ang), 0, std::cos(ang)};
    b.triangle("sliver", c - 0.5 * len * d, c + 0.5 * len * d, c + width * side, m, id++);
  }
  // Zero area: collinear points and a repeated vertex.
  b.triangle("collinear", {-1, 0, 1}, {0, 0, 1.5}, {1, 0, 2}, m, id++);
  b.triangle("repeated", {0.5, 0, 0.5}, {0.5, 0, 0.5}, {1.5, 0, 1.0}, m, id++);
  b.triangle("point", {0.2, 0, 0.2}, {0.2, 0, 0.2}, {0.2, 0, 0.2}, m, id++);
  light(*s, {0, -3, 3}, glm::vec3(4.0f));
  finish(*s);
  return s;
}

// Geometry crossing the near plane and passing behind the camera: the clipper decides.
std::unique_ptr<GoldenScene> near_plane() {
  auto s = start("near_plane", "floor and walls through the near plane and behind the camera");
  Builder b(s->statics);
  const int m = b.material({0.6f, 0.6f, 0.6f});
  const int m2 = b.material({0.9f, 0.4f, 0.3f});
  s->camera = make_camera(192, 144, 80, {0, 0, 1.6}, {0.4, 3, 1.2});
  b.grid("floor", {-50, -50, 0}, {100, 0, 0}, {0, 100, 0}, 2, 2, m, 1, true);
  // A wall at an angle that starts 2 cm from the camera centre (inside the near distance).
  b.grid("close_wall", {0.3, -0.4, 0}, {0.0, 2.0, 0}, {0, 0, 3}, 3, 3, m2, 20, true);
  // Triangle with one vertex behind the camera and two in front.
  b.triangle("behind", {-0.5, -1, 1.8}, {-0.8, 2.5, 0.9}, {-0.1, 2.0, 2.2}, m2, 40);
  // A vertex exactly on the near plane distance along the optical axis direction.
  const glm::dvec3 eye{0, 0, 1.6};
  const glm::dvec3 f = glm::normalize(glm::dvec3(0.4, 3, 1.2) - eye);
  b.triangle("on_near", eye + 0.05 * f, eye + glm::dvec3(0.6, 1.5, -0.5),
             eye + glm::dvec3(0.9, 1.2, 0.3), m, 41);
  light(*s, {0, 2, 2.8}, glm::vec3(3.0f));
  finish(*s);
  return s;
}

// Far geometry: depth values crowd towards 1; layered quads close behind each other test the
// 24-bit rounding and the order rule together.
std::unique_ptr<GoldenScene> far_geometry() {
  auto s = start("far_geometry", "quads from 30 m to 40 km with layers close behind them");
  Builder b(s->statics);
  const int m = b.material({0.7f, 0.7f, 0.7f});
  const int m2 = b.material({0.3f, 0.5f, 0.9f});
  s->camera = make_camera(192, 144, 50, {0, 0, 1.5}, {0, 100, 1.5});
  const double dist[5] = {30, 300, 3000, 12000, 40000};
  std::uint16_t id = 1;
  for (int i = 0; i < 5; ++i) {
    const double d = dist[i], w = d * 0.18, x = (i - 2) * d * 0.19;
    const glm::dvec3 o{x - w / 2, d, 1.5 - w / 2};
    // Front quad facing -y, then one layer 0.1% of the distance behind, offset sideways, drawn
    // after it, and one layer drawn first slightly behind.
    b.grid("layer_behind_first", o + glm::dvec3(w * 0.3, d * 0.0005, w * 0.1), {0, 0, w}, {w, 0, 0},
           1, 1, m2, id++, false);
    b.grid("front", o, {0, 0, w}, {w, 0, 0}, 2, 2, m, id++, false);
    b.grid("layer_behind", o + glm::dvec3(-w * 0.2, d * 0.001, -w * 0.2), {0, 0, w}, {w, 0, 0}, 1,
           1, m2, id++, false);
  }
  // A ground plane to the horizon.
  b.grid("ground", {-20000, 1, 0}, {40000, 0, 0}, {0, 40000, 0}, 4, 4, m, id++, false);
  light(*s, {0, 10, 5}, glm::vec3(6.0f), 0.001f);
  finish(*s);
  return s;
}

// Thin walls: box walls 0.2 m and 1 mm thick seen obliquely, and coplanar overlapping quads
// (the first drawn keeps the pixel).
std::unique_ptr<GoldenScene> thin_walls() {
  auto s = start("thin_walls", "0.2 m and 1 mm walls seen obliquely, coplanar overlaps");
  Builder b(s->statics);
  const int m = b.material({0.8f, 0.75f, 0.7f});
  const int m2 = b.material({0.4f, 0.6f, 0.4f});
  s->camera = make_camera(192, 144, 75, {-3.5, -2.8, 1.7}, {1, 1.5, 1.2});
  b.box("wall_a", {0, 0}, 2.0, 0.1, 0, 3, 0.0, 3, m, 1);
  b.box("wall_b", {0, 2}, 2.0, 0.0005, 0, 3, 0.0, 3, m2, 2);
  b.box("wall_c", {2.2, 1}, 0.1, 1.0, 0, 3, 0.0, 2, m, 3);
  // Coplanar overlap on the floor: two grids, second drawn later, same plane.
  b.grid("floor_first", {-3, -3, 0}, {6, 0, 0}, {0, 6, 0}, 3, 3, m, 4, false);
  b.grid("floor_second", {-1, -2, 0}, {3, 0, 0}, {0, 3, 0}, 5, 5, m2, 5, false);
  light(*s, {-1, -1, 2.8}, glm::vec3(4.0f));
  light(*s, {1.5, 3, 2.5}, glm::vec3(0.5f, 1.0f, 2.0f));
  finish(*s);
  return s;
}

// Many small triangles (about 0.3 to 3 pixels), random orientation and depth, one batch.
std::unique_ptr<GoldenScene> many_small() {
  auto s = start("many_small", "20000 triangles of 0.3 to 3 pixels in one batch");
  Builder b(s->statics);
  const int m = b.material({0.6f, 0.5f, 0.8f});
  s->camera = make_camera(256, 192, 60, {0, -6, 1.5}, {0, 0, 1.5});
  Mesh mesh;
  mesh.name = "dust";
  mesh.material = m;
  mesh.object_id = 1;
  RandomStream rs(20261214, 2, 0);
  for (int i = 0; i < 20000; ++i) {
    const glm::dvec3 c{rs.uniform(-3, 3), rs.uniform(-2, 2), rs.uniform(0, 3)};
    const double size = rs.uniform(0.01, 0.08);
    glm::dvec3 p[3];
    for (auto& q : p) q = c + size * normal3(rs);
    glm::dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
    n = glm::length(n) > 0 ? glm::normalize(n) : glm::dvec3(0, 0, 1);
    for (auto& q : p) {
      mesh.indices.push_back(std::uint32_t(mesh.positions.size()));
      mesh.positions.push_back(glm::vec3(q));
      mesh.normals.push_back(glm::vec3(n));
      mesh.uvs.push_back(glm::vec2(0));
    }
  }
  s->statics.meshes.push_back(std::move(mesh));
  s->statics.object_names[1] = "dust";
  light(*s, {2, -3, 3}, glm::vec3(6.0f));
  finish(*s);
  return s;
}

// Triangles reaching thousands of viewport widths outside, and crossing several clip planes
// at once (no guard band: the clipper cuts them).
std::unique_ptr<GoldenScene> huge_triangles() {
  auto s = start("huge_triangles", "triangles far outside the viewport, crossing many planes");
  Builder b(s->statics);
  const int m = b.material({0.5f, 0.5f, 0.9f});
  const int m2 = b.material({0.9f, 0.8f, 0.3f});
  s->camera = make_camera(192, 144, 60, {0, 0, 1.5}, {0, 10, 1.5});
  b.triangle("giant", {-5000, 20, -3000}, {5000, 20, -3000}, {0, 20, 9000}, m, 1);
  b.triangle("sweep", {-800, 5, 1.0}, {900, 60, 2.2}, {0.5, 8, 40}, m2, 2);
  b.triangle("through_near", {-3, -2, 1.0}, {4, 30, 1.4}, {-1, 12, -5}, m, 3);
  b.triangle("corner", {-0.05, 0.3, 1.45}, {3000, 9, 2000}, {-2000, 9, -1500}, m2, 4);
  light(*s, {0, 5, 4}, glm::vec3(10.0f), 0.01f);
  finish(*s);
  return s;
}

// Textured, perspective-correct: a checker floor receding to the horizon and noise panels with
// boxes, two lights.
std::unique_ptr<GoldenScene> textured_boxes() {
  auto s = start("textured_boxes",
                 "textured floor and panel, 10 static boxes, 10 dynamic ones with instance ids");
  Builder b(s->statics);
  const int checker_tex = b.texture(checker(16, 16, 2, {200, 190, 170}, {60, 70, 90}));
  const int noise_tex = b.texture(noise(8, 8, 5));
  const int floor_m = b.material({1.0f, 1.0f, 1.0f}, checker_tex);
  const int panel_m = b.material({0.9f, 0.9f, 0.9f}, noise_tex);
  const int box_m = b.material({0.75f, 0.55f, 0.4f});
  s->camera = make_camera(192, 144, 70, {-1, -6, 1.7}, {0.5, 2, 0.8});
  std::uint16_t id = 1;
  b.grid("floor", {-10, -10, 0}, {20, 0, 0}, {0, 20, 0}, 4, 4, floor_m, id++, false, {37, 37});
  b.grid("panel", {-3, 4, 0.5}, {6, 0, 0}, {0, 0, 2}, 2, 1, panel_m, id++, false, {3.0, 1.0});
  // Every other box is a dynamic mesh with an instance id (as people are), drawn after the
  // static geometry with a dynamic material, through make_draw_list's dynamic path.
  StaticGeometry dyn;
  Builder db(dyn);
  const int dyn_m = db.material({0.45f, 0.6f, 0.8f});
  std::uint16_t instance = 1;
  RandomStream rs(20261214, 3, 0);
  for (int i = 0; i < 20; ++i) {
    const glm::dvec2 at{rs.uniform(-4, 4), rs.uniform(-2, 6)};
    const double hx = rs.uniform(0.1, 0.4);
    const double hy = rs.uniform(0.1, 0.4);
    const double h = rs.uniform(0.3, 1.8);
    const double yaw = rs.uniform(0, kPi);
    if (i % 2 == 0)
      b.box("box", at, hx, hy, 0, h, yaw, 2, box_m, id++);
    else
      db.box("visitor", at, hx, hy, 0, h, yaw, 2, dyn_m, 0, instance++);
  }
  s->dynamic = std::move(dyn.meshes);
  s->dynamic_materials = std::move(dyn.materials);
  light(*s, {-2, 0, 2.8}, glm::vec3(4.0f, 3.6f, 3.0f));
  light(*s, {3, 3, 2.5}, glm::vec3(1.0f, 1.5f, 3.0f));
  finish(*s);
  return s;
}

// Shadow volumes: dynamic boxes (instance ids, like people) casting shadows from three coloured
// lights onto a floor, a wall and each other; one caster crosses the camera plane (partly
// behind the camera), one touches the floor, two overlap as seen from a light.
std::unique_ptr<GoldenScene> shadow_scene(const std::string& name, glm::dvec3 eye,
                                          glm::dvec3 target) {
  auto s = start(name, "dynamic boxes casting stencil shadows from three coloured lights");
  Builder b(s->statics);
  const int floor_m = b.material({0.7f, 0.7f, 0.7f});
  const int wall_m = b.material({0.8f, 0.75f, 0.7f});
  s->camera = make_camera(192, 144, 70, eye, target);
  b.grid("floor", {-10, -10, 0}, {20, 0, 0}, {0, 20, 0}, 4, 4, floor_m, 1, false);
  b.grid("wall", {-6, 5, 0}, {12, 0, 0}, {0, 0, 4}, 3, 2, wall_m, 2, false);
  StaticGeometry dyn;
  Builder db(dyn);
  const int dyn_m = db.material({0.5f, 0.6f, 0.8f});
  db.box("on_floor", {0.0, 1.0}, 0.3, 0.3, 0.0, 1.7, 0.3, 1, dyn_m, 0, 1);
  db.box("floating", {-1.5, 2.0}, 0.5, 0.2, 1.0, 0.8, 0.0, 1, dyn_m, 0, 2);
  db.box("overlap", {-1.2, 2.2}, 0.3, 0.3, 0.2, 0.4, 0.7, 1, dyn_m, 0, 3);
  db.box("long_bar", {1.5, -3.0}, 0.15, 4.0, 2.2, 0.2, 0.0, 1, dyn_m, 0, 4);
  s->dynamic = std::move(dyn.meshes);
  s->dynamic_materials = std::move(dyn.materials);
  light(*s, {-2, -1, 3.5}, glm::vec3(6.0f, 2.0f, 1.5f));
  light(*s, {3, 0, 3.0}, glm::vec3(1.5f, 5.0f, 2.0f));
  light(*s, {0, 3.5, 3.8}, glm::vec3(1.5f, 2.0f, 6.0f));
  finish(*s);
  s->shadows =
      std::make_unique<ShadowVolumes>(build_shadow_volumes(s->dynamic, s->list.lights, s->camera));
  s->list.shadows = s->shadows.get();
  return s;
}

// Exact window positions: a DrawList written directly in clip space with w = 1, so window
// x = (x_c + 1) W / 2 is exact. Vertices on pixel centres (edges through centres: the fill rule
// decides), on half sub-pixel steps (the snapping rounds a tie), and on a 1/1024 lattice; one
// id per triangle, overlapping at varied depths.
std::unique_ptr<GoldenScene> snap_ties() {
  auto s = start("snap_ties", "clip-space triangles on pixel centres and snapping ties");
  s->camera = make_camera(128, 96, 60, {0, 0, 0}, {0, 1, 0});
  DrawList& l = s->list;
  l.width = 128;
  l.height = 96;
  l.near = 0.05f;
  l.materials = {{glm::vec3(0.6f, 0.7f, 0.8f), -1}};
  l.ambient = glm::vec3(0.2f);
  l.lights.push_back({glm::vec3(0, 0, -2), glm::vec3(2.0f), glm::vec3(1, 0, 0.1f)});
  RandomStream rs(20261214, 4, 0);
  auto vertex = [&](double wx, double wy, double z) {
    DrawVertex v;
    v.clip = glm::vec4(float(wx / 64.0 - 1.0), float(wy / 48.0 - 1.0), float(z), 1.0f);
    v.world = glm::vec3(float(wx / 64.0), float(wy / 48.0), float(z));
    v.normal = glm::vec3(0, 0, -1);
    v.uv = glm::vec2(0);
    l.vertices.push_back(v);
  };
  std::uint16_t id = 1;
  auto tri = [&](glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, double za, double zb, double zc) {
    const std::uint32_t base = std::uint32_t(l.vertices.size());
    vertex(a.x, a.y, za);
    vertex(b.x, b.y, zb);
    vertex(c.x, c.y, zc);
    DrawBatch batch;
    batch.first_index = std::uint32_t(l.indices.size());
    batch.index_count = 3;
    batch.object_id = id++;
    l.indices.insert(l.indices.end(), {base, base + 1, base + 2});
    l.batches.push_back(batch);
  };
  // Pixel-centre grid in front of the rest: 6 x 9 cells of 8 pixels, vertices on centres.
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 6; ++i) {
      const glm::dvec2 p{8.0 * i + 16.5, 8.0 * j + 12.5};
      const double z = 0.05 + 0.01 * ((i + j) % 3);
      tri(p, p + glm::dvec2(8, 0), p + glm::dvec2(8, 8), z, z, z);
      tri(p, p + glm::dvec2(8, 8), p + glm::dvec2(0, 8), z, z, z);
    }
  // Snapping ties: positions k + m / 256 + 1 / 512 (exactly between two sub-pixel steps).
  for (int k = 0; k < 60; ++k) {
    auto tie = [&](double lo, double hi) {
      const double whole = std::floor(rs.uniform(lo, hi));
      const double steps = std::floor(rs.uniform(0, 256));
      return whole + steps / 256.0 + 1 / 512.0;
    };
    const glm::dvec2 a{tie(0, 120), tie(0, 90)}, b{tie(0, 120), tie(0, 90)},
        c{tie(0, 120), tie(0, 90)};
    const glm::dvec3 z = uniform3(rs, 0.1, 0.9);
    tri(a, b, c, z.x, z.y, z.z);
  }
  // Lattice points at 1/1024 pixel with sloped depth: small and large, overlapping.
  for (int k = 0; k < 200; ++k) {
    auto q = [&](double lo, double hi) { return std::floor(rs.uniform(lo, hi) * 1024) / 1024; };
    const glm::dvec2 c{q(0, 128), q(0, 96)};
    const double r = std::pow(2.0, rs.uniform(-2, 5));
    const glm::dvec2 b = c + glm::dvec2{q(-r, r), q(-r, r)};
    const glm::dvec2 d = c + glm::dvec2{q(-r, r), q(-r, r)};
    const glm::dvec3 z = uniform3(rs, 0.2, 0.8);
    tri(c, b, d, z.x, z.y, z.z);
  }
  return s;
}

// A perspective soup: 3000 random triangles at depths 0.1 m to 200 m, one id each, crossing
// each other (depth-plane rounding decides the intersection lines) and the frustum planes.
std::unique_ptr<GoldenScene> triangle_soup() {
  auto s = start("triangle_soup", "3000 intersecting random triangles, 0.1 m to 200 m");
  s->scene.ambient = glm::vec3(0.25f);
  Builder b(s->statics);
  const int m = b.material({0.7f, 0.7f, 0.6f});
  s->camera = make_camera(256, 192, 70, {0, 0, 1.5}, {0, 10, 1.5});
  RandomStream rs(20261214, 5, 0);
  std::uint16_t id = 1;
  for (int i = 0; i < 3000; ++i) {
    const double dist = std::exp(rs.uniform(std::log(0.1), std::log(200.0)));
    const glm::dvec3 c{rs.uniform(-0.8, 0.8) * dist, dist, 1.5 + rs.uniform(-0.6, 0.6) * dist};
    const double size = dist * rs.uniform(0.02, 0.5);
    glm::dvec3 p[3];
    for (auto& q : p) q = c + size * normal3(rs);
    b.triangle("soup", p[0], p[1], p[2], m, id++);
  }
  light(*s, {0, 3, 3}, glm::vec3(5.0f), 0.02f);
  finish(*s);
  return s;
}

// ---- light_*: the baked light with people, through World ----------------------------------
//
// Four rooms in a 2 x 2 block (12 x 10 m, walls 3 m), one coloured lamp each (radius 9 m),
// walls between them with doors A-B, A-C and B-D and none between C and D:
//
//      y=10 +-----------+-----------+
//           | C  blue   |  D amber  |   the amber lamp stands 0.7 m behind the C-D wall, level
//           |     by_wall  [] shadow|   with `by_wall` on the other side; the pedestal [] east
//           | bust      |           |   of the lamp throws a static shadow to the east, across
//      y=5  +---door----+-------door+   which `shadow_walker` walks (door B-D kept at the east
//           | A  red    door B green|   end so the green light through it misses that shadow);
//      y=0  +---door----+-----------+   `doorway` walks from A into B and is in the door at
//          x=0         x=6        x=12  the frame; the visitor group enters A from the south
//                                       door and heads north for the bust in C.
//
// Grey walls (albedo 0.5) keep the bounce low enough for the static shadow to read. Untextured
// (no paintings): software and GL give the same bytes on every pixel.
constexpr const char* kLightRoomsJson = R"json({
  "name": "light rooms",
  "seed": 4242,
  "fps": 25,
  "ambient": [0.04, 0.04, 0.04],
  "floor_plan": {
    "wall_height": 3.0,
    "wall_thickness": 0.2,
    "rooms": [
      {"id": "red_room", "polygon": [[0, 0], [6, 0], [6, 5], [0, 5]],
       "floor_albedo": [0.6, 0.6, 0.6], "wall_albedo": [0.5, 0.5, 0.5]},
      {"id": "green_room", "polygon": [[6, 0], [12, 0], [12, 5], [6, 5]],
       "floor_albedo": [0.6, 0.6, 0.6], "wall_albedo": [0.5, 0.5, 0.5]},
      {"id": "blue_room", "polygon": [[0, 5], [6, 5], [6, 10], [0, 10]],
       "floor_albedo": [0.6, 0.6, 0.6], "wall_albedo": [0.5, 0.5, 0.5]},
      {"id": "amber_room", "polygon": [[6, 5], [12, 5], [12, 10], [6, 10]],
       "floor_albedo": [0.6, 0.6, 0.6], "wall_albedo": [0.5, 0.5, 0.5]}
    ],
    "doors": [
      {"id": "entry", "at": [3, 0], "width": 1.4, "height": 2.4},
      {"id": "red_green", "at": [6, 2.5], "width": 1.4, "height": 2.4},
      {"id": "red_blue", "at": [3, 5], "width": 1.4, "height": 2.4},
      {"id": "green_amber", "at": [11, 5], "width": 1.2, "height": 2.4}
    ]
  },
  "exhibits": [
    {"id": "column", "kind": "pedestal", "room": "amber_room", "at": [8.2, 7.5],
     "size": [0.6, 0.6], "height": 1.2, "labels": ["column"], "albedo": [0.75, 0.72, 0.7]},
    {"id": "bust", "kind": "pedestal", "room": "blue_room", "at": [1.2, 6.0],
     "size": [0.5, 0.5], "height": 1.1, "labels": ["bust"], "albedo": [0.7, 0.7, 0.7]}
  ],
  "lights": [
    {"id": "red_lamp", "position": [2.5, 2.0, 2.6], "intensity": [1.6, 0.15, 0.12],
     "attenuation": [1, 0.1, 0.05], "radius": 9},
    {"id": "green_lamp", "position": [9.5, 2.5, 2.6], "intensity": [0.15, 1.4, 0.2],
     "attenuation": [1, 0.1, 0.05], "radius": 9},
    {"id": "blue_lamp", "position": [2.0, 7.5, 2.6], "intensity": [0.2, 0.3, 1.8],
     "attenuation": [1, 0.1, 0.05], "radius": 9},
    {"id": "amber_lamp", "position": [6.8, 7.5, 2.6], "intensity": [1.6, 1.2, 0.4],
     "attenuation": [1, 0.1, 0.05], "radius": 9}
  ],
  "cameras": [
    {"id": "lamp_behind_wall", "width": 192, "height": 144, "position": [0.6, 9.4, 2.4],
     "look_at": [6, 7, 0.5], "hfov_deg": 80},
    {"id": "doorway_from_red", "width": 192, "height": 144, "position": [4.2, 4.5, 2.0],
     "look_at": [6.5, 2.3, 1.0], "hfov_deg": 70},
    {"id": "doorway_from_green", "width": 192, "height": 144, "position": [11.4, 3.6, 1.8],
     "look_at": [5.5, 2.5, 1.0], "hfov_deg": 70},
    {"id": "static_shadow", "width": 192, "height": 144, "position": [9.6, 5.4, 2.8],
     "look_at": [9.4, 7.6, 0.0], "hfov_deg": 90},
    {"id": "coloured", "width": 192, "height": 144, "position": [0.4, 0.4, 2.6],
     "look_at": [6, 5, 0.8], "hfov_deg": 90}
  ],
  "groups": [
    {"id": "visitors", "size": 4, "tastes": {"bust": 1.0}, "strategy": "casual",
     "entry_time": 0, "entry_door": "entry", "time_budget": 600, "speed": 1.0}
  ],
  "people": [
    {"id": "doorway", "at": [4.4, 2.5], "heading": 0, "velocity": [0.4, 0]},
    {"id": "shadow_walker", "at": [9.3, 9.1], "heading": -1.5708, "velocity": [0, -0.4]},
    {"id": "by_wall", "at": [5.4, 7.5], "heading": 3.1416}
  ]
})json";

// The frame every light_* camera is rendered at: 4 s in, `doorway` at x = 6 (in the door),
// `shadow_walker` at y = 7.5 (in the column's shadow), the visitors inside the red room.
constexpr int kLightFrame = 100;

constexpr struct {
  const char* camera;
  const char* shows;
} kLightCameras[] = {
    {"lamp_behind_wall",
     "the blue room next to the wall behind which the amber lamp stands: no amber light on its "
     "floor or on the person by the wall"},
    {"doorway_from_red",
     "a person in the red-green door, lit by both lamps, seen from the red room (lit red); "
     "its shadows fall on both rooms' floors"},
    {"doorway_from_green", "the same person seen from the green room (lit green)"},
    {"static_shadow",
     "the pedestal's baked shadow from the amber lamp with a person walking through it; the "
     "person's own shadow is labelled only where it leaves the baked shadow"},
    {"coloured",
     "the red room with the visitor group, the blue and green rooms through their doors"},
};

std::vector<std::unique_ptr<GoldenScene>> light_scenes() {
  std::vector<std::unique_ptr<GoldenScene>> v;
  auto world = std::make_shared<World>(parse_scene(kLightRoomsJson, "light_rooms"));
  // Without the bake or the crowd (no Embree) these frames would be other pictures.
  if (!world->light_baked() || !world->visitor_groups_simulated()) return v;
  const FrameContent content = world->people_at(kLightFrame);
  for (const auto& c : kLightCameras) {
    const Camera* cam = world->scene().find_camera(c.camera);
    if (!cam) throw Error(std::string("golden: light_rooms has no camera ") + c.camera);
    v.push_back(
        world_frame_scene(world, content, *cam, std::string("light_") + c.camera,
                          "light_rooms at frame " + std::to_string(kLightFrame) + ": " + c.shows));
  }
  return v;
}

}  // namespace

std::vector<std::unique_ptr<GoldenScene>> targeted_scenes() {
  std::vector<std::unique_ptr<GoldenScene>> v;
  v.push_back(shared_edges());
  v.push_back(fans());
  v.push_back(slivers());
  v.push_back(near_plane());
  v.push_back(far_geometry());
  v.push_back(thin_walls());
  v.push_back(many_small());
  v.push_back(huge_triangles());
  v.push_back(textured_boxes());
  v.push_back(shadow_scene("shadows_outside", {-1, -6, 2.5}, {0, 1.5, 0.8}));
  // The camera under the floating box, inside its volume from the first light.
  v.push_back(shadow_scene("shadows_inside", {-1.425, 2.45, 1.085}, {1.0, -2.0, 0.0}));
  v.push_back(snap_ties());
  v.push_back(triangle_soup());
  for (auto& s : light_scenes()) v.push_back(std::move(s));
  return v;
}

namespace {

std::string file_safe(std::string id) {
  for (char& c : id)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') c = '_';
  return id;
}

// The frame of each museum camera: crowd visitors (ids 1..15) in view at 256x192, found by
// scanning every 100th frame of the first two minutes (`synmov render --channels instance`).
// Frames in increasing order cost one simulation to the last of them.
constexpr struct {
  const char* camera;
  int frame;
  const char* who;
} kPeopleFrames[] = {
    {"cam_entrance", 800, "the family and the students at the entrance"},
    {"cam_renaissance", 2300, "students and the tourists among the paintings"},
    {"cam_egypt", 2800, "the scholars close by, a placed person standing"},
    {"cam_modern", 2900, "the family and the students"},
};

}  // namespace

std::vector<int> cull_check_frames() {
  return {0, 400, 800, 1500, 2300, 2800, 2900};
}

std::vector<std::string> museum_people_names() {
  std::vector<std::string> v;
  for (const auto& p : kPeopleFrames) v.push_back("museum_people_" + file_safe(p.camera));
  return v;
}

std::vector<std::unique_ptr<GoldenScene>> museum_people_scenes(int width, int height) {
  std::vector<std::unique_ptr<GoldenScene>> v;
  auto world = std::make_shared<World>(builtin_museum());
  if (!world->visitor_groups_simulated()) return v;
  for (const auto& p : kPeopleFrames) {
    const Camera* cam = world->scene().find_camera(p.camera);
    if (!cam) throw Error(std::string("golden: the museum has no camera ") + p.camera);
    const FrameContent content = world->people_at(p.frame);
    v.push_back(world_frame_scene(
        world, content, cam->resized(width, height), "museum_people_" + file_safe(cam->id),
        "built-in museum with its people at frame " + std::to_string(p.frame) + " from camera " +
            cam->id + ": " + p.who));
  }
  return v;
}

std::vector<std::unique_ptr<GoldenScene>> museum_scenes(int width, int height) {
  std::vector<std::unique_ptr<GoldenScene>> v;
  WorldOptions wo;
  wo.people = false;
  auto world = std::make_shared<World>(builtin_museum(), wo);
  const FrameContent nobody = world->people_at(0);
  for (const Camera& cam : world->scene().cameras) {
    auto s = std::make_unique<GoldenScene>();
    s->name = "museum_" + file_safe(cam.id);
    s->description = "built-in museum (baked light, nobody in it) from camera " + cam.id;
    s->scene = world->scene();
    s->camera = cam.resized(width, height);
    s->list = world->draw_list(nobody, s->camera);
    s->world = world;
    v.push_back(std::move(s));
  }
  return v;
}

}  // namespace synmov::golden
