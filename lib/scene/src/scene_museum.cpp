// The built-in museum: scenes/museum.json compiled into the library (museum_json.cpp is
// generated from it by lib/CMakeLists.txt), so no scenes/ folder is needed at run time.
#include "scene_internal.h"

namespace synmov {

std::string_view builtin_museum_json() {
  return scene_detail::embedded_museum_json();
}

Scene builtin_museum() {
  return parse_scene(builtin_museum_json(), "<built-in museum>");
}

}  // namespace synmov
