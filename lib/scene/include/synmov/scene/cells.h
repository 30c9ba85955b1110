// synmov scene: cells and portals. Every room is a cell and every door between two rooms a
// portal; a camera sees its own room and the rooms behind doors it can see (paper Section 2: the
// engine draws only what a camera can see). The answers are conservative: a room reported
// invisible cannot contribute a pixel to the camera's frame (walls are opaque and cover the
// room edges up to the ceiling), so skipping it changes nothing (docs/lighting.md, culling).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "synmov/scene/camera.h"
#include "synmov/scene/model.h"
#include "synmov/scene/plan_layout.h"
#include "synmov/scene/static_geometry.h"

namespace synmov {

/// A mesh belongs to a room when its footprint (the x-y bounding box of its vertices) comes
/// within the wall thickness plus this slack of the room's outline, or lies inside it. Metres.
inline constexpr double kCellMembershipSlack = 1.0e-3;

/// Per mesh, the rooms (indices into FloorPlan::rooms, increasing) it belongs to. A mesh in no
/// room (outside the building) gets an empty list and is always drawn.
std::vector<std::vector<int>> mesh_rooms(const Scene& scene, std::span<const Mesh> meshes);

/// Per room, 1 when `camera` may see into it: its own room, then recursively every room behind
/// a door whose opening (the door rectangle on the wall's centre line) is not wholly outside
/// one plane of the camera's view frustum. When the camera stands in no room (outside, inside a
/// wall, above the ceiling) every room is visible.
std::vector<std::uint8_t> visible_rooms(const Scene& scene, const PlanLayout& layout,
                                        const Camera& camera);

/// Per mesh, 1 when it is to be drawn for a camera that sees `rooms_visible`: it belongs to a
/// visible room or to none.
std::vector<std::uint8_t> meshes_seen(const std::vector<std::vector<int>>& mesh_rooms,
                                      const std::vector<std::uint8_t>& rooms_visible);

}  // namespace synmov
