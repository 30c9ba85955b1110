// The closed-mesh analysis (synmov/render/mesh_check.h): welding and edge pairing, shared by
// shadow-volume casters (shadow_volume.cpp) and check_mesh's report.
#include "synmov/render/mesh_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <numeric>
#include <tuple>

namespace synmov {
namespace {

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Exact-position welding. Sorting by the float bits orders the welded vertices independently
// of hashing and of input order, and welds only equal bits (NaNs of the same bits included).
void weld(std::span<const glm::vec3> positions, MeshEdges& m) {
  const std::size_t nv = positions.size();
  std::vector<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t>> keys(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    const glm::vec3& p = positions[i];
    // +0 and -0 weld: positions compare by value.
    const float q[3] = {p.x == 0.0f ? 0.0f : p.x, p.y == 0.0f ? 0.0f : p.y,
                        p.z == 0.0f ? 0.0f : p.z};
    std::uint32_t b[3];
    std::memcpy(b, q, sizeof b);
    keys[i] = {b[0], b[1], b[2], std::uint32_t(i)};
  }
  std::sort(keys.begin(), keys.end());
  m.vertex_of.resize(nv);
  for (std::size_t k = 0; k < nv; ++k) {
    const auto& [x, y, z, i] = keys[k];
    if (k == 0 || std::get<0>(keys[k - 1]) != x || std::get<1>(keys[k - 1]) != y ||
        std::get<2>(keys[k - 1]) != z)
      m.first_vertex.push_back(i);
    m.vertex_of[i] = std::uint32_t(m.first_vertex.size() - 1);
  }
}

}  // namespace

MeshEdges pair_mesh_edges(std::span<const glm::vec3> positions,
                          std::span<const std::uint32_t> indices, bool weld_equal_positions) {
  MeshEdges m;
  const std::size_t nv = positions.size();
  if (weld_equal_positions) {
    weld(positions, m);
  } else {
    m.vertex_of.resize(nv);
    std::iota(m.vertex_of.begin(), m.vertex_of.end(), 0u);
    m.first_vertex = m.vertex_of;
  }
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    std::uint32_t v[3];
    bool in_range = true;
    for (int e = 0; e < 3 && in_range; ++e) {
      const std::uint32_t idx = indices[t + e];
      if (idx >= nv) {
        if (m.out_of_range_triangles == 0) m.first_out_of_range_index = idx;
        ++m.out_of_range_triangles;
        in_range = false;
      } else {
        v[e] = m.vertex_of[idx];
      }
    }
    if (!in_range) continue;
    if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) {
      ++m.repeated_vertex_triangles;
      continue;
    }
    m.indices.insert(m.indices.end(), v, v + 3);
  }
  // Directed edges (from, to, triangle edge slot), sorted by the undirected pair.
  struct Edge {
    std::uint32_t lo, hi, from, slot;
  };
  const std::size_t nt = m.indices.size() / 3;
  std::vector<Edge> edges;
  edges.reserve(nt * 3);
  for (std::size_t t = 0; t < nt; ++t)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = m.indices[3 * t + e], b = m.indices[3 * t + (e + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b), a, std::uint32_t(3 * t + e)});
    }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    return std::tie(x.lo, x.hi, x.slot) < std::tie(y.lo, y.hi, y.slot);
  });
  m.neighbour.assign(nt * 3, 0);
  for (std::size_t k = 0; k < edges.size();) {
    std::size_t j = k, from_lo = 0;
    for (; j < edges.size() && edges[j].lo == edges[k].lo && edges[j].hi == edges[k].hi; ++j)
      from_lo += edges[j].from == edges[k].lo;
    const std::size_t n = j - k, from_hi = n - from_lo;
    m.inconsistent_edges += (from_lo > 1 ? from_lo - 1 : 0) + (from_hi > 1 ? from_hi - 1 : 0);
    if (n == 1) ++m.boundary_edges;
    if (n > 2) ++m.non_manifold_edges;
    if (n == 2 && from_lo == 1) {
      m.neighbour[edges[k].slot] = edges[k + 1].slot / 3;
      m.neighbour[edges[k + 1].slot] = edges[k].slot / 3;
    } else if (m.bad_edge_triangles == 0) {
      m.bad_edge_lo = edges[k].lo;
      m.bad_edge_hi = edges[k].hi;
      m.bad_edge_triangles = n;
    }
    k = j;
  }
  return m;
}

std::string MeshCheckReport::summary() const {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "%zu triangles, %zu vertices, %zu components, %s, %zu boundary / %zu non-manifold "
                "/ %zu inconsistent edges, %zu non-manifold vertices, %zu degenerate, volume %.6f "
                "m^3 (min component %.6f)",
                triangles, vertices, components, closed() ? "closed" : "open", boundary_edges,
                non_manifold_edges, inconsistent_edges, non_manifold_vertices, degenerate_triangles,
                signed_volume, min_component_volume);
  return buf;
}

MeshCheckReport check_mesh(std::span<const glm::vec3> positions,
                           std::span<const std::uint32_t> indices,
                           const MeshCheckOptions& options) {
  const MeshEdges m = pair_mesh_edges(positions, indices, options.weld_equal_positions);
  MeshCheckReport r;
  r.triangles = indices.size() / 3;
  r.vertices = m.first_vertex.size();
  r.bad_indices = m.out_of_range_triangles;
  r.degenerate_triangles = m.repeated_vertex_triangles;
  r.boundary_edges = m.boundary_edges;
  r.non_manifold_edges = m.non_manifold_edges;
  r.inconsistent_edges = m.inconsistent_edges;
  const std::size_t nt = m.indices.size() / 3;

  // Vertex links: around a manifold vertex the opposite edges (b, c) of its triangles (v, b, c)
  // form exactly one cycle.
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> link(r.vertices);
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t* v = &m.indices[3 * t];
    for (int k = 0; k < 3; ++k) link[v[k]].push_back({v[(k + 1) % 3], v[(k + 2) % 3]});
  }
  for (auto& l : link) {
    if (l.empty()) continue;
    std::map<std::uint32_t, std::uint32_t> next;
    bool ok = true;
    for (const auto& [b, c] : l)
      if (!next.emplace(b, c).second) ok = false;
    if (ok) {
      std::uint32_t cur = l.front().first;
      std::size_t steps = 0;
      do {
        const auto it = next.find(cur);
        if (it == next.end()) {
          ok = false;
          break;
        }
        cur = it->second;
        ++steps;
      } while (cur != l.front().first && steps <= l.size());
      ok = ok && cur == l.front().first && steps == l.size();
    }
    if (!ok) ++r.non_manifold_vertices;
  }

  // Area of the proper triangles (input positions), components by shared edges and the signed
  // volume of each (divergence theorem), summed in input triangle order.
  UnionFind uf(r.vertices);
  for (std::size_t t = 0; t < nt; ++t) {
    uf.unite(m.indices[3 * t], m.indices[3 * t + 1]);
    uf.unite(m.indices[3 * t + 1], m.indices[3 * t + 2]);
  }
  std::map<std::uint32_t, double> volume;
  for (std::size_t t = 0; t < r.triangles; ++t) {
    const std::uint32_t i0 = indices[3 * t], i1 = indices[3 * t + 1], i2 = indices[3 * t + 2];
    if (i0 >= positions.size() || i1 >= positions.size() || i2 >= positions.size()) continue;
    const std::uint32_t w0 = m.vertex_of[i0], w1 = m.vertex_of[i1], w2 = m.vertex_of[i2];
    if (w0 == w1 || w1 == w2 || w0 == w2) continue;
    const glm::dvec3 a = positions[i0], b = positions[i1], c = positions[i2];
    if (!(0.5 * glm::length(glm::cross(b - a, c - a)) >= options.min_triangle_area))
      ++r.degenerate_triangles;
    const double v6 = glm::dot(a, glm::cross(b, c)) / 6.0;
    volume[uf.find(w0)] += v6;
    r.signed_volume += v6;
  }
  r.components = volume.size();
  r.min_component_volume = 0.0;
  bool first = true;
  for (const auto& [root, v] : volume) {
    if (first || v < r.min_component_volume) r.min_component_volume = v;
    first = false;
  }
  return r;
}

MeshCheckReport check_mesh(const Mesh& mesh, const MeshCheckOptions& options) {
  return check_mesh(mesh.positions, mesh.indices, options);
}

}  // namespace synmov
