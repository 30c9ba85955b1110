// Golden scenes: small targeted scenes built in code, each turned into a DrawList through
// lib's make_draw_list exactly as the real pipeline does, so both backends are fed the same
// floats. Each scene stresses one part of rasterization that the two backends must agree on.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "synmov/lib.h"
#include "synmov/world.h"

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
  /// museum_people scenes: the World that made the frame; `list.textures` points into its
  /// statics (shared by the scenes of one simulation), `statics` above stays empty.
  std::shared_ptr<World> world;

  GoldenScene() = default;
  GoldenScene(const GoldenScene&) = delete;
  GoldenScene& operator=(const GoldenScene&) = delete;
};

/// The targeted scenes, in a fixed order (names unique). They end with the light_* scenes: a
/// four-room scene with coloured lamps, a pedestal, placed people and a visitor group, made
/// through world/ as museum_people_scenes is (baked light, people, shadow volumes) from five
/// cameras at one frame; left out when this build has no bake or crowd (no Embree).
std::vector<std::unique_ptr<GoldenScene>> targeted_scenes();

/// The built-in museum seen from each of its cameras (resized to width x height), named
/// "museum_<camera id>" (characters outside [A-Za-z0-9_-] replaced by '_').
std::vector<std::unique_ptr<GoldenScene>> museum_scenes(int width, int height);

/// Names of museum_people_scenes, without simulating anything.
std::vector<std::string> museum_people_names();

/// The built-in museum WITH its people, made through world/ exactly as `synmov render` makes a
/// frame (people at frame f, draw list, shadow volumes), from each camera (resized to width x
/// height) at a frame where crowd visitors are in its view; named "museum_people_<camera id>".
/// Empty when this build cannot simulate the museum's visitor groups (no crowd/).
std::vector<std::unique_ptr<GoldenScene>> museum_people_scenes(int width, int height);

/// Frames of the museum the culling check renders from every camera (increasing: one
/// simulation reaches them all).
std::vector<int> cull_check_frames();

}  // namespace synmov::golden
