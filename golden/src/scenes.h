// Golden scenes: small targeted scenes built in code, each turned into a DrawList through
// lib's make_draw_list exactly as the real pipeline does, so both backends are fed the same
// floats. Each scene stresses one part of rasterization that the two backends must agree on.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "synmov/lib.h"

namespace synmov::golden {

/// A scene ready to render. Non-copyable: `list.textures` points into `statics`.
struct GoldenScene {
  std::string name;         ///< file-name safe, e.g. "shared_edges"
  std::string description;  ///< what it stresses
  Scene scene;
  StaticGeometry statics;
  std::vector<Mesh> dynamic;                ///< dynamic meshes (people-like: instance ids)
  std::vector<Material> dynamic_materials;  ///< their materials
  Camera camera;
  DrawList list;
  /// Shadow volumes of the dynamic meshes (shadow scenes only; list.shadows points here).
  std::unique_ptr<ShadowVolumes> shadows;

  GoldenScene() = default;
  GoldenScene(const GoldenScene&) = delete;
  GoldenScene& operator=(const GoldenScene&) = delete;
};

/// The targeted scenes, in a fixed order (names unique).
std::vector<std::unique_ptr<GoldenScene>> targeted_scenes();

/// The built-in museum seen from each of its cameras (resized to width x height), named
/// "museum_<camera id>" (characters outside [A-Za-z0-9_-] replaced by '_').
std::vector<std::unique_ptr<GoldenScene>> museum_scenes(int width, int height);

}  // namespace synmov::golden
