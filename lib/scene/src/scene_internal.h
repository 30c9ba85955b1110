// Private scene limits, tolerances and the semantic validator shared by the JSON loader and
// build_static_geometry. docs/scene-format.md lists every value here.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "synmov/scene.h"
#include "synmov/scene/plan_layout.h"  // kOnWallTolerance

namespace synmov::scene_detail {

// Input bounds: keep every scene small enough that validation and geometry stay fast
// (the fuzzer relies on them to never hang).
inline constexpr std::size_t kMaxSceneBytes = std::size_t(16) << 20;  ///< bytes of JSON text
inline constexpr int kMaxJsonDepth = 32;                    ///< nesting of arrays and objects
inline constexpr std::size_t kMaxEntities = 4096;           ///< per array (rooms, exhibits, ...)
inline constexpr std::size_t kMaxPolygonVertices = 1024;    ///< per room
inline constexpr std::size_t kMaxTotalRoomVertices = 4096;  ///< all rooms together
inline constexpr std::size_t kMaxLabels = 64;               ///< labels per exhibit
inline constexpr std::size_t kMaxIdLength = 64;             ///< characters of an id or label
inline constexpr std::size_t kMaxNameLength = 256;          ///< characters of the scene name
inline constexpr double kMaxCoordinate = 1.0e4;             ///< |x|, |y|, |z| in metres
inline constexpr double kMinLightRadius = 1.0e-3;           ///< metres (a light's range)
inline constexpr double kMaxLightRadius = 1.0e6;            ///< metres
inline constexpr double kMaxIntensity = 1.0e6;              ///< light / ambient RGB, linear units
/// Smallest size of anything built (wall height, door width and height, exhibit size and
/// height), metres: at 1e-300 m the cross products that orient the faces underflow to zero and
/// geometry building broke an invariant; a millimetre is far below anything real.
inline constexpr double kMinSize = 1e-3;
/// Narrowest look-at field of view, degrees: below it fx passes 1e7 pixels at 8192 wide.
inline constexpr double kMinHfovDeg = 0.1;
/// Frames per second: people are stepped once a frame (dt = 1 / fps), and a step longer than
/// 1 s lets a walker cross a room between two looks at its neighbours (at fps 1e-300 it crossed
/// the world and Embree aborted).
inline constexpr double kMinFps = 1.0;
inline constexpr double kMaxFps = 1000.0;
/// People in a scene (group sizes plus placed people): instance ids are 16 bit, 0 = nobody.
inline constexpr long kMaxPeople = 65535;

// Tolerances (the on-wall tolerance is synmov::kOnWallTolerance, synmov/scene/plan_layout.h).
inline constexpr double kOrthonormalTolerance = 1e-6;  ///< max |R R^T - I| entry
inline constexpr double kDoorClearance = 0.3;  ///< metres kept free of pedestals in front of
                                               ///< and behind a door opening (from the wall face)
inline constexpr double kPaintingThickness = 0.02;  ///< metres, paintings stand off the wall face
inline constexpr double kPersonRadius =
    kPlacedPersonRadius;                                ///< metres, people placements clear walls
inline constexpr double kMaxSpeed = 10.0;               ///< metres per second
inline constexpr std::size_t kMaxRouteWaypoints = 256;  ///< per placed person's route

/// `text` with every byte outside printable ASCII written as \xHH: what a hostile file puts in
/// a string (NUL, a terminal escape sequence) never reaches the terminal through a message.
std::string printable(std::string_view text);

/// Escapes a JSON pointer reference token ("~" -> "~0", "/" -> "~1").
std::string pointer_token(std::string_view key);

/// Semantic validation of a scene (what the JSON grammar cannot express): id uniqueness and
/// references, room outlines (reoriented counter-clockwise here), doors on walls, exhibits,
/// cameras, lights, groups and people inside the building. Throws SceneError with JSON-pointer
/// paths that match the scene file layout (array order is preserved by the loader).
void validate_scene(Scene& scene);

/// True when painting `e` hangs on edge `edge` of the counter-clockwise outline `poly`: its
/// centre lies on the edge (kOnWallTolerance) and its width fits between the inner wall faces
/// of the neighbouring edges (half a wall thickness at a right angle, more at acute corners).
/// Validation and geometry both hang a painting on the first edge for which this holds.
bool painting_fits(const Exhibit& e, const std::vector<glm::dvec2>& poly, std::size_t edge,
                   double wall_thickness);

/// The built-in museum text, generated at build time from scenes/museum.json.
std::string_view embedded_museum_json();

}  // namespace synmov::scene_detail
