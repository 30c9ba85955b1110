// Small floor plans built in code for the fields tests and benchmarks.
#pragma once

#include <string>
#include <vector>

#include "synmov/lib.h"

namespace synmov::fields::test {

inline Room room(std::string id, std::vector<glm::dvec2> poly) {
  Room r;
  r.id = std::move(id);
  r.polygon = std::move(poly);
  return r;
}

inline Exhibit pedestal(std::string id, std::string room_id, glm::dvec2 at,
                        std::vector<std::string> labels = {}, glm::dvec2 size = {0.6, 0.6},
                        double yaw = 0.0) {
  Exhibit e;
  e.id = std::move(id);
  e.kind = ExhibitKind::Pedestal;
  e.room = std::move(room_id);
  e.at = at;
  e.size = size;
  e.yaw = yaw;
  e.labels = std::move(labels);
  return e;
}

inline Exhibit painting(std::string id, std::string room_id, glm::dvec2 at,
                        std::vector<std::string> labels = {}, double width = 1.2) {
  Exhibit e = pedestal(std::move(id), std::move(room_id), at, std::move(labels), {width, 1.0});
  e.kind = ExhibitKind::Painting;
  return e;
}

inline Door door(std::string id, glm::dvec2 at, double width = 1.2) {
  Door d;
  d.id = std::move(id);
  d.at = at;
  d.width = width;
  return d;
}

inline VisitorGroup group(std::string id, std::map<std::string, double> tastes,
                          VisitStrategy strategy, std::string entry, double budget = 600) {
  VisitorGroup g;
  g.id = std::move(id);
  g.tastes = std::move(tastes);
  g.strategy = strategy;
  g.entry_door = std::move(entry);
  g.time_budget = budget;
  g.speed = 1.2;
  return g;
}

/// A 10 x 8 m convex room: a pedestal and a painting on the east wall.
inline Scene convex_room() {
  Scene s;
  s.name = s.source = "<convex room>";
  s.plan.rooms = {room("hall", {{0, 0}, {10, 0}, {10, 8}, {0, 8}})};
  s.exhibits = {pedestal("statue", "hall", {3, 4}, {"sculpture"}),
                painting("picture", "hall", {10, 5}, {"painting"})};
  return s;
}

/// An L-shaped room; the pedestal in one arm cannot see the other arm.
inline Scene l_room() {
  Scene s;
  s.name = s.source = "<L room>";
  s.plan.rooms = {room("ell", {{0, 0}, {10, 0}, {10, 4}, {4, 4}, {4, 10}, {0, 10}})};
  s.exhibits = {pedestal("vase", "ell", {8, 2}, {"ceramics"}),
                pedestal("bust", "ell", {2, 8}, {"sculpture"}, {0.5, 0.8}, 0.5)};
  return s;
}

/// Two rooms sharing the wall x = 6 with a 1.2 m door near its lower end; an entry door.
inline Scene two_rooms() {
  Scene s;
  s.name = s.source = "<two rooms>";
  s.plan.rooms = {room("west", {{0, 0}, {6, 0}, {6, 5}, {0, 5}}),
                  room("east", {{6, 0}, {12, 0}, {12, 5}, {6, 5}})};
  s.plan.doors = {door("link", {6, 1.2}), door("entry", {2, 0}, 1.4)};
  s.exhibits = {pedestal("amphora", "west", {3, 3}, {"ceramics"}),
                pedestal("helmet", "east", {10, 3.5}, {"arms"}, {0.5, 0.5}, 0.3),
                painting("fresco", "east", {12, 2}, {"painting"})};
  return s;
}

/// A 12 x 10 m room with six pillars (pedestals) between the exhibit and much of the room.
inline Scene pillared_room() {
  Scene s;
  s.name = s.source = "<pillared room>";
  s.plan.rooms = {room("nave", {{0, 0}, {12, 0}, {12, 10}, {0, 10}})};
  s.plan.doors = {door("entry", {6, 0}, 1.6)};
  s.exhibits = {pedestal("altar", "nave", {6, 8.5}, {"religion"}, {1.2, 0.6})};
  int k = 0;
  for (double x : {3.0, 6.0, 9.0})
    for (double y : {3.5, 6.5})
      s.exhibits.push_back(pedestal("pillar" + std::to_string(k++), "nave", {x, y}, {"pillar"},
                                    {0.7, 0.7}, x == 6.0 ? 0.7853981633974483 : 0.0));
  return s;
}

/// Two rooms with no door between them: the east exhibit cannot be reached.
inline Scene closed_rooms() {
  Scene s = two_rooms();
  s.name = s.source = "<closed rooms>";
  s.plan.doors = {door("entry", {2, 0}, 1.4)};
  return s;
}

}  // namespace synmov::fields::test
