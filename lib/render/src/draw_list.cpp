#include <algorithm>
#include <cfloat>
#include <cmath>
#include <string>

#include "synmov/render.h"

namespace synmov {

namespace {

bool finite3(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// True when the axis-aligned box [lo, hi] lies wholly outside one frustum plane of the camera.
// Only a conservative test: meshes that pass may still be invisible; the rasterizer clips.
bool box_outside_frustum(const Camera& cam, const glm::dvec3& lo, const glm::dvec3& hi) {
  glm::dvec3 corners[8];
  for (int i = 0; i < 8; ++i)
    corners[i] = {(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z};
  return points_outside_frustum(cam.clip_from_world(), corners, 8);
}

void append_mesh(DrawList& list, const Mesh& mesh, const Camera& cam, int material_offset,
                 const glm::dmat4& M) {
  if (mesh.indices.empty()) return;
  if (mesh.indices.size() % 3 != 0)
    throw Error("mesh '" + mesh.name + "': index count " + std::to_string(mesh.indices.size()) +
                " is not a multiple of 3");
  if (mesh.normals.size() != mesh.positions.size() ||
      (!mesh.uvs.empty() && mesh.uvs.size() != mesh.positions.size()))
    throw Error("mesh '" + mesh.name + "': normals/uvs do not match the vertex count");
  if ((mesh.chart >= 0) != !mesh.lightmap.empty() ||
      (!mesh.lightmap.empty() && mesh.lightmap.size() != mesh.positions.size()))
    throw Error("mesh '" + mesh.name +
                "': lightmap coordinates must be given for every vertex exactly when the mesh "
                "has a chart");
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const glm::vec3& p = mesh.positions[i];
    if (!finite3(p) || !finite3(mesh.normals[i]))
      throw Error("mesh '" + mesh.name + "': vertex " + std::to_string(i) +
                  " has a non-finite position or normal");
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  if (box_outside_frustum(cam, lo, hi)) return;
  const std::uint32_t base = std::uint32_t(list.vertices.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const glm::dvec4 c = M * glm::dvec4(glm::dvec3(mesh.positions[i]), 1.0);
    DrawVertex v;
    v.clip = glm::vec4(float(c.x), float(c.y), float(c.z), float(c.w));
    v.world = mesh.positions[i];
    v.normal = mesh.normals[i];
    v.uv = mesh.uvs.empty() ? glm::vec2(0.0f) : mesh.uvs[i];
    v.lightmap = mesh.lightmap.empty() ? glm::vec2(0.0f) : mesh.lightmap[i];
    list.vertices.push_back(v);
  }
  DrawBatch b;
  b.first_index = std::uint32_t(list.indices.size());
  b.index_count = std::uint32_t(mesh.indices.size());
  b.material = material_offset + mesh.material;
  b.object_id = mesh.object_id;
  b.instance_id = mesh.instance_id;
  b.chart = mesh.chart;
  b.light_factor = mesh.light_factor;
  b.indirect = mesh.indirect;
  for (std::uint32_t idx : mesh.indices) {
    if (idx >= mesh.positions.size())
      throw Error("mesh '" + mesh.name + "': index " + std::to_string(idx) + " out of range");
    list.indices.push_back(base + idx);
  }
  list.batches.push_back(b);
}

}  // namespace

ShadingLight shading_light(const PointLight& l) {
  ShadingLight s{glm::vec3(l.position), l.intensity, glm::vec3(l.constant, l.linear, l.quadratic)};
  // A radius so large that 1 / radius^2 is not a normal float means no window.
  const double inv = 1.0 / (l.radius * l.radius);
  s.inv_radius2 = (std::isfinite(l.radius) && inv >= double(FLT_MIN)) ? float(inv) : 0.0f;
  return s;
}

DrawList make_draw_list(const Scene& scene, const StaticGeometry& statics,
                        std::span<const Mesh> dynamic, std::span<const Material> dynamic_materials,
                        const Camera& camera, std::span<const std::uint8_t> static_drawn,
                        std::span<const std::uint8_t> dynamic_drawn) {
  if (!static_drawn.empty() && static_drawn.size() != statics.meshes.size())
    throw Error("make_draw_list: static_drawn has " + std::to_string(static_drawn.size()) +
                " entries for " + std::to_string(statics.meshes.size()) + " static meshes");
  if (!dynamic_drawn.empty() && dynamic_drawn.size() != dynamic.size())
    throw Error("make_draw_list: dynamic_drawn has " + std::to_string(dynamic_drawn.size()) +
                " entries for " + std::to_string(dynamic.size()) + " dynamic meshes");
  if (camera.width <= 0 || camera.height <= 0 || !(camera.fx > 0) || !(camera.fy > 0) ||
      !(camera.near > 0))
    throw Error("camera '" + camera.id +
                "': impossible intrinsics (need width, height, fx, fy, "
                "near > 0)");
  DrawList list;
  list.width = camera.width;
  list.height = camera.height;
  list.near = float(camera.near);
  list.materials = statics.materials;
  list.materials.insert(list.materials.end(), dynamic_materials.begin(), dynamic_materials.end());
  list.textures = statics.textures.empty() ? nullptr : &statics.textures;
  list.charts = statics.charts.empty() ? nullptr : &statics.charts;
  list.ambient = scene.ambient;
  for (const PointLight& l : scene.lights) list.lights.push_back(shading_light(l));
  const glm::dmat4 M = camera.clip_from_world();
  for (std::size_t i = 0; i < statics.meshes.size(); ++i)
    if (static_drawn.empty() || static_drawn[i]) append_mesh(list, statics.meshes[i], camera, 0, M);
  const int dyn_offset = int(statics.materials.size());
  for (std::size_t i = 0; i < dynamic.size(); ++i) {
    const Mesh& m = dynamic[i];
    if (m.material < 0 || std::size_t(m.material) >= dynamic_materials.size())
      throw Error("dynamic mesh '" + m.name + "': material index out of range");
    if (dynamic_drawn.empty() || dynamic_drawn[i]) append_mesh(list, m, camera, dyn_offset, M);
  }
  for (const DrawBatch& b : list.batches)
    SYNMOV_INVARIANT(b.material >= 0 && std::size_t(b.material) < list.materials.size(),
                     "draw_batch_material_in_range");
  return list;
}

namespace {

std::string batch_where(std::size_t b) {
  return "draw list: batch " + std::to_string(b) + ": ";
}

}  // namespace

void validate_draw_list(const DrawList& list) {
  if (list.width < 1 || list.height < 1 || list.width > kMaxImageSide ||
      list.height > kMaxImageSide)
    throw Error("draw list: size " + std::to_string(list.width) + "x" +
                std::to_string(list.height) + " is outside [1, " + std::to_string(kMaxImageSide) +
                "] in either direction");
  for (std::size_t i = 0; i < list.vertices.size(); ++i) {
    const glm::vec4& c = list.vertices[i].clip;
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z) || !std::isfinite(c.w))
      throw Error("draw list: vertex " + std::to_string(i) + " has a non-finite clip coordinate");
  }
  for (std::uint32_t idx : list.indices)
    if (idx >= list.vertices.size())
      throw Error("draw list: index " + std::to_string(idx) + " is out of range (" +
                  std::to_string(list.vertices.size()) + " vertices)");
  for (std::size_t b = 0; b < list.batches.size(); ++b) {
    const DrawBatch& batch = list.batches[b];
    if (batch.index_count % 3 != 0)
      throw Error(batch_where(b) + "index count " + std::to_string(batch.index_count) +
                  " is not a multiple of 3");
    if (std::uint64_t(batch.first_index) + batch.index_count > list.indices.size())
      throw Error(batch_where(b) + "indices [" + std::to_string(batch.first_index) + ", +" +
                  std::to_string(batch.index_count) + ") run past the index list");
    if (batch.material < 0 || std::size_t(batch.material) >= list.materials.size())
      throw Error(batch_where(b) + "material " + std::to_string(batch.material) +
                  " is out of range");
    if (batch.chart >= 0) {
      if (list.charts == nullptr || std::size_t(batch.chart) >= list.charts->size())
        throw Error(batch_where(b) + "lightmap chart " + std::to_string(batch.chart) +
                    " is not in the draw list");
      const LightmapChart& c = (*list.charts)[batch.chart];
      const std::size_t n = std::size_t(std::max(c.width, 0)) * std::size_t(std::max(c.height, 0));
      if (c.width < 1 || c.height < 1 || c.width > kMaxImageSide || c.height > kMaxImageSide ||
          c.visible.size() != n || c.indirect.size() != n)
        throw Error(batch_where(b) + "lightmap chart " + std::to_string(batch.chart) +
                    " is not a non-empty chart with one visibility and one indirect value per "
                    "texel");
    } else if (batch.chart != -1) {
      throw Error(batch_where(b) + "chart " + std::to_string(batch.chart) + " is not -1 or >= 0");
    }
    for (float f : batch.light_factor)
      if (!(f >= 0.0f && f <= 1.0f))
        throw Error(batch_where(b) + "a light factor is outside [0, 1]");
    if (!finite3(batch.indirect) || batch.indirect.x < 0 || batch.indirect.y < 0 ||
        batch.indirect.z < 0)
      throw Error(batch_where(b) + "indirect light is not finite and >= 0");
    const int tex = list.materials[batch.material].texture;
    if (tex >= 0) {
      if (list.textures == nullptr || std::size_t(tex) >= list.textures->size())
        throw Error(batch_where(b) + "texture " + std::to_string(tex) + " is not in the draw list");
      const Image<std::uint8_t>& img = (*list.textures)[tex];
      if (img.channels != 3 || img.width < 1 || img.height < 1 ||
          img.pixels.size() != std::size_t(img.width) * img.height * 3)
        throw Error(batch_where(b) + "texture " + std::to_string(tex) +
                    " is not a non-empty 3-channel image");
    }
  }
}

}  // namespace synmov
