// synmov scene: parsing, validating and loading scene files; the built-in museum.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include "synmov/scene/model.h"

namespace synmov {

/// Parses and validates a scene. Throws SceneError naming `source_name`, the JSON path and the
/// problem (unknown key, wrong type, non-finite number, self-intersecting room, fx <= 0, door
/// not on a wall, ...).
Scene parse_scene(std::string_view json_text, std::string_view source_name);
/// Reads and parses a scene file. Throws SceneError (also when the file cannot be read).
Scene load_scene(const std::filesystem::path& path);
/// Ids (of rooms, doors, exhibits, lights, cameras, groups and people) name objects and become
/// file and folder names: `synmov render` writes <out>/<camera id>/... An id is 1 to 64 bytes
/// from [A-Za-z0-9_.-] and does not start with '.', so it is never "." or "..", never hidden and
/// never holds a separator, NUL or control character. Returns why `id` is not such an id (the
/// id itself quoted with non-printable bytes escaped), or "" when it is. The loader and the
/// validator (so also scenes built in code) both refuse ids through this one function.
std::string id_problem(std::string_view id);
/// The built-in museum (scenes/museum.json, embedded at build time).
Scene builtin_museum();
std::string_view builtin_museum_json();

}  // namespace synmov
