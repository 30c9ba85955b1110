// synmov render: the closed-mesh analysis, written once. Shadow-volume casters must be closed,
// consistently oriented 2-manifolds (build_shadow_volumes refuses others, naming the edge);
// check_mesh reports the same analysis, plus vertex manifoldness, components and volume, for
// models being built or imported (characters/).
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <string>
#include <vector>

#include "synmov/scene/static_geometry.h"

namespace synmov {

/// A triangle mesh with its vertices welded and its edges paired.
struct MeshEdges {
  /// Input vertex -> welded vertex. Welding: vertices of exactly the same position (float
  /// bits, +0 = -0) are one vertex, numbered in increasing order of their position bits;
  /// without welding, the identity.
  std::vector<std::uint32_t> vertex_of;
  /// Welded vertex -> the lowest input vertex at its position.
  std::vector<std::uint32_t> first_vertex;
  /// Triangles over welded vertices in input order, without those with an index out of range
  /// or a repeated welded vertex (no area; their two proper edges cancel, so dropping them
  /// keeps a closed mesh closed).
  std::vector<std::uint32_t> indices;
  std::size_t out_of_range_triangles = 0;  ///< skipped: an index >= the vertex count
  std::uint32_t first_out_of_range_index = 0;
  std::size_t repeated_vertex_triangles = 0;  ///< skipped: a welded vertex twice
  /// Over the undirected edges of `indices`:
  std::size_t boundary_edges = 0;      ///< in one triangle
  std::size_t non_manifold_edges = 0;  ///< in more than two triangles
  /// Directed edge uses beyond the first (an edge run twice the same way: flipped triangles).
  std::size_t inconsistent_edges = 0;
  /// The first undirected edge (by welded vertex pair) not in exactly two triangles running it
  /// in opposite directions; `bad_edge_triangles` == 0 when there is none (then the mesh is a
  /// closed, consistently oriented 2-manifold along its edges).
  std::uint32_t bad_edge_lo = 0, bad_edge_hi = 0;
  std::size_t bad_edge_triangles = 0;
  /// Per triangle edge 3 t + e of `indices` (from corner e to e + 1): the adjacent triangle.
  /// Complete only when there is no bad edge.
  std::vector<std::uint32_t> neighbour;

  bool closed_oriented() const { return bad_edge_triangles == 0 && !indices.empty(); }
};

/// Welds (when `weld_equal_positions`) and pairs the edges of `indices` (triangles, a trailing
/// partial triangle ignored) over `positions`. Never throws on bad input: it is counted.
MeshEdges pair_mesh_edges(std::span<const glm::vec3> positions,
                          std::span<const std::uint32_t> indices, bool weld_equal_positions);

struct MeshCheckOptions {
  /// Treat vertices at exactly the same position as one vertex (meshes split at texture seams,
  /// such as MD3 surfaces, are closed only after welding; shadow casters are always welded).
  bool weld_equal_positions = false;
  /// Triangles with area below this are degenerate, square metres.
  double min_triangle_area = 1e-10;
};

struct MeshCheckReport {
  std::size_t triangles = 0;
  std::size_t vertices = 0;               ///< after welding when welding
  std::size_t boundary_edges = 0;         ///< undirected edges used by one triangle
  std::size_t non_manifold_edges = 0;     ///< undirected edges used by more than two triangles
  std::size_t inconsistent_edges = 0;     ///< edges used twice in the same direction
  std::size_t non_manifold_vertices = 0;  ///< vertices whose triangle fan is not one disc
  std::size_t degenerate_triangles = 0;   ///< repeated index or area < min_triangle_area
  std::size_t bad_indices = 0;            ///< triangles with an index >= vertex count
  std::size_t components = 0;             ///< edge-connected components
  double signed_volume = 0.0;             ///< cubic metres, > 0 when normals point outwards
  double min_component_volume = 0.0;      ///< smallest signed volume of a component
  bool closed() const { return triangles > 0 && boundary_edges == 0 && non_manifold_edges == 0; }
  /// Closed, 2-manifold, consistently and outwardly oriented, no degenerate triangles.
  bool valid_shadow_caster() const {
    return closed() && inconsistent_edges == 0 && non_manifold_vertices == 0 &&
           degenerate_triangles == 0 && bad_indices == 0 && min_component_volume > 0.0;
  }
  /// One line for people, e.g. "1200 triangles, closed, 2-manifold, volume 0.071 m^3".
  std::string summary() const;
};

/// Closedness, manifoldness and orientation of a triangle mesh (pair_mesh_edges, then vertex
/// fans, edge-connected components and signed volumes). Never throws on bad input.
MeshCheckReport check_mesh(std::span<const glm::vec3> positions,
                           std::span<const std::uint32_t> indices,
                           const MeshCheckOptions& options = {});
MeshCheckReport check_mesh(const Mesh& mesh, const MeshCheckOptions& options = {});

}  // namespace synmov
