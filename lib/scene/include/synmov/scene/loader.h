// synmov scene: parsing, validating and loading scene files; the built-in museum.
#pragma once

#include <filesystem>
#include <string_view>
#include "synmov/scene/model.h"

namespace synmov {

/// Parses and validates a scene. Throws SceneError naming `source_name`, the JSON path and the
/// problem (unknown key, wrong type, non-finite number, self-intersecting room, fx <= 0, door
/// not on a wall, ...).
Scene parse_scene(std::string_view json_text, std::string_view source_name);
/// Reads and parses a scene file. Throws SceneError (also when the file cannot be read).
Scene load_scene(const std::filesystem::path& path);
/// The built-in museum (scenes/museum.json, embedded at build time).
Scene builtin_museum();
std::string_view builtin_museum_json();

}  // namespace synmov
