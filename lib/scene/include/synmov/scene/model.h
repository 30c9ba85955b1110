// synmov scene: the scene model (floor plan, exhibits, lights, cameras, visitors, people).
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <map>
#include <string>
#include <string_view>
#include <vector>
#include "synmov/scene/camera.h"

namespace synmov {
/// Point light. Irradiance contribution at distance d: intensity / (constant + linear d +
/// quadratic d^2), times the Lambert cosine.
struct PointLight {
  std::string id;
  glm::dvec3 position{0.0};   ///< world, metres
  glm::vec3 intensity{1.0f};  ///< linear RGB, >= 0
  float constant = 1.0f;      ///< attenuation, >= 0; constant + linear + quadratic > 0
  float linear = 0.0f;        ///< per metre
  float quadratic = 0.0f;     ///< per square metre
  /// Range, metres, > 0. The contribution is multiplied by the window
  /// (max(0, 1 - (d / radius)^4))^2, so it is exactly zero at d >= radius: culling by range is
  /// exact (docs/shading.md). A scene file may omit it: the loader then puts it where the
  /// unwindowed attenuation falls to kDefaultRadiusFalloff of its value at d = 0.
  double radius = 1.0e30;
};
/// Default light radius: the distance where 1 / (c + l d + q d^2) falls to this fraction of
/// 1 / c (or of 1 / (c + l + q) when c is 0).
inline constexpr double kDefaultRadiusFalloff = 1.0 / 256.0;

struct Room {
  std::string id;
  std::vector<glm::dvec2> polygon;  ///< floor outline, metres, counter-clockwise seen from +z
  glm::vec3 floor_albedo{0.6f};
  glm::vec3 wall_albedo{0.8f};
  glm::vec3 ceiling_albedo{0.9f};
};

/// A door is a gap in the wall that contains `at`: width along the wall, height from the floor.
struct Door {
  std::string id;
  glm::dvec2 at{0.0};   ///< centre of the opening on the wall line, metres
  double width = 1.2;   ///< metres, > 0
  double height = 2.2;  ///< metres, (0, wall height]
};

struct FloorPlan {
  std::vector<Room> rooms;
  std::vector<Door> doors;
  double wall_height = 3.0;     ///< metres
  double wall_thickness = 0.2;  ///< metres; walls are centred on the room edges
};

enum class ExhibitKind { Pedestal, Painting };

/// An exhibit. A pedestal is a box standing on the floor, centred at `at`, footprint `size`
/// (x, y extents before `yaw`), `height` tall. A painting hangs on the wall through `at`, facing
/// into `room`; `size` is (width, height) and `height` is the height of its centre.
struct Exhibit {
  std::string id;
  ExhibitKind kind = ExhibitKind::Pedestal;
  std::vector<std::string> labels;  ///< descriptive labels; group tastes are keyed by label
  std::string room;                 ///< id of the room it stands in / faces
  glm::dvec2 at{0.0};               ///< metres
  glm::dvec2 size{0.6, 0.6};        ///< metres
  double height = 1.0;              ///< metres
  double yaw = 0.0;                 ///< radians about +z (pedestals)
  glm::vec3 albedo{0.7f, 0.6f, 0.5f};
};

enum class VisitStrategy { Casual, TimeLimited, Planned };

/// A group of visitors (simulated by crowd/; parsed and validated by lib).
struct VisitorGroup {
  std::string id;
  int size = 1;                          ///< visitors, >= 1
  std::map<std::string, double> tastes;  ///< label -> weight in [0, 1]
  VisitStrategy strategy = VisitStrategy::Casual;
  double entry_time = 0.0;     ///< seconds, >= 0
  std::string entry_door;      ///< door id
  double time_budget = 600.0;  ///< seconds, > 0
  double speed = 1.2;          ///< leader speed v_l, metres per second, > 0
};

/// What a placed person does at the end of their route.
enum class RouteRepeat {
  Loop,          ///< walks back to `at` (routed) and starts again
  BackAndForth,  ///< walks the same path back to `at`, then forward again
  Once,          ///< stands at the last waypoint from then on
};

/// A person placed by the scene file. Either stands (no velocity, no route), walks straight at
/// a constant `velocity` until the body would come closer than its radius to a wall, a
/// pedestal or an exterior door opening and then stands there, or patrols a `route`: from `at`
/// through each waypoint in turn at `speed`, every leg routed on the floor plan through doors
/// and around walls and pedestals (synmov/scene/plan_router.h; docs/scene-format.md).
struct PersonPlacement {
  std::string id;
  glm::dvec2 at{0.0};             ///< metres; where the person is at time 0
  double heading = 0.0;           ///< radians about +z, 0 = facing +x (a route overrides it)
  glm::dvec2 velocity{0.0};       ///< metres per second, world frame (not with a route)
  std::vector<glm::dvec2> route;  ///< waypoints after `at`, metres; empty: no route
  double speed = 1.0;             ///< walking speed along the route, m/s, (0, 10]
  RouteRepeat repeat = RouteRepeat::Loop;
};

/// The longest stretch of scene time anything may ask for, seconds (about 11.6 days): entry
/// times, time budgets, the time of a rendered frame, a simulated duration. Past it the work is
/// hours of stepping for a number nobody meant.
inline constexpr double kMaxSceneSeconds = 1.0e6;

struct Scene {
  std::string name;
  std::string source;  ///< file it was loaded from, or "<built-in museum>"
  std::uint64_t seed = 1;
  double fps = 25.0;         ///< frames per second, in [1, 1000]
  glm::vec3 ambient{0.05f};  ///< linear RGB ambient term, >= 0
  FloorPlan plan;
  std::vector<Exhibit> exhibits;
  std::vector<PointLight> lights;
  std::vector<Camera> cameras;
  std::vector<VisitorGroup> groups;
  std::vector<PersonPlacement> people;

  const Camera* find_camera(std::string_view id) const;
  /// The person id of people[i]: visitors take 1..N (N = the sum of the group sizes, in the
  /// order they enter), placed people N+1, N+2, ... in scene order. Ids are instance ids.
  std::uint32_t placed_person_id(std::size_t i) const;
};

}  // namespace synmov
