// synmov render: the draw list both backends rasterize (everything but rasterization).
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>
#include "synmov/base/image.h"
#include "synmov/scene/model.h"
#include "synmov/scene/static_geometry.h"

namespace synmov {
// backends so they can only differ in how they rasterize and shade.

/// Per-vertex input of the rasterizer. `clip` is float, computed from double and rounded once.
struct DrawVertex {
  glm::vec4 clip;    ///< clip coordinates (see synmov/scene/camera.h)
  glm::vec3 world;   ///< world position, metres (for shading)
  glm::vec3 normal;  ///< world unit normal
  glm::vec2 uv;
  glm::vec2 lightmap{0.0f};  ///< chart coordinates in texels (batches with chart >= 0)
};

/// A run of triangles sharing material and ids, drawn in list order.
struct DrawBatch {
  std::uint32_t first_index = 0, index_count = 0;  ///< into DrawList::indices, multiple of 3
  int material = 0;
  std::uint16_t object_id = 0;
  std::uint16_t instance_id = 0;
  /// Baked light: chart >= 0 samples DrawList::charts[chart] at the interpolated
  /// DrawVertex::lightmap; chart -1 uses light_factor and indirect (Mesh, static_geometry.h).
  int chart = -1;
  std::array<float, kMaxBakedLights> light_factor = Mesh::filled_light_factors(1.0f);
  glm::vec3 indirect{0.0f};
};

struct ShadingLight {
  glm::vec3 position;     ///< world, metres
  glm::vec3 intensity;    ///< linear RGB
  glm::vec3 attenuation;  ///< constant, linear, quadratic
  /// float(1 / radius^2) (PointLight::radius), 0 for no range window.
  float inv_radius2 = 0.0f;
};

/// A frame's draw list for one camera. Submission order is the batch order then index order;
/// both backends draw in exactly that order (depth test less-than: the first of equal depths
/// wins).
struct ShadowVolumes;

struct DrawList {
  int width = 0, height = 0;
  float near = 0.05f;
  std::vector<DrawVertex> vertices;
  std::vector<std::uint32_t> indices;
  std::vector<DrawBatch> batches;
  std::vector<Material> materials;
  const std::vector<Image<std::uint8_t>>* textures = nullptr;  ///< may be null when none used
  const std::vector<LightmapChart>* charts = nullptr;  ///< may be null when no batch has a chart
  glm::vec3 ambient{0.0f};
  std::vector<ShadingLight> lights;
  /// Shadow volumes of this frame (build_shadow_volumes), or null for no shadows. Not owned;
  /// must outlive every render of the list. Its light indices refer to `lights`.
  const ShadowVolumes* shadows = nullptr;
};

/// The shading form of a scene light (inv_radius2 from PointLight::radius).
ShadingLight shading_light(const PointLight& l);

/// Builds the draw list for one camera: static geometry then dynamic meshes, meshes whose
/// bounding box lies wholly outside the view frustum skipped. Dynamic meshes use materials
/// appended after the static ones (dynamic_materials) so a mesh's `material` indexes
/// static.materials.size() + i for dynamic material i. `static_drawn` and `dynamic_drawn`, when
/// not empty, have one entry per static / dynamic mesh: 0 skips it (cells and portals,
/// synmov/scene/cells.h). Throws Error on a non-finite vertex.
DrawList make_draw_list(const Scene& scene, const StaticGeometry& statics,
                        std::span<const Mesh> dynamic, std::span<const Material> dynamic_materials,
                        const Camera& camera, std::span<const std::uint8_t> static_drawn = {},
                        std::span<const std::uint8_t> dynamic_drawn = {});

/// The input rules of both backends, checked once at their door so that a list one backend
/// rejects the other rejects too: size in [1, kMaxImageSide] both ways, finite clip
/// coordinates, indices in range, batch index counts a multiple of 3 and inside the index list,
/// materials and textures in range, textures non-empty 3-channel images. Throws Error naming
/// the vertex, index or batch.
void validate_draw_list(const DrawList& list);

// Shading (the same definition in both backends; docs/shading.md has the operation order)
//
// colour = albedo * texture * (ambient + E + sum_l contribution_l), clamped to [0, 1], then sRGB.
// contribution_l = intensity_l * max(0, dot(n, L)) / (c + l d + q d^2) * window_l(d) * V_l,
// window_l = (max(0, 1 - (d^2 / radius_l^2)^2))^2, L = unit vector from the surface point to the
// light, d its distance; n is flipped to face the camera when it faces away (two-sided
// lighting). V_l (static visibility, [0, 1]) and E (indirect irradiance) are the bilinear
// lightmap of the batch's chart, or the batch's light_factor and indirect. Lights whose stencil
// shadow covers the pixel are left out (subtractive shadows). All in float, per pixel, from
// perspective-correct interpolated world position, normal and lightmap coordinate.

}  // namespace synmov
