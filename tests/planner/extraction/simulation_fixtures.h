#pragma once
// Shared scenes of the simulation tests: a sphere cast and pieces cut from it.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <queue>
#include <vector>

#include "planner/extraction/mold_piece.h"
#include "tests/planner/helpers/test_meshes.h"

namespace flexcast::testing {

/// Faces of `mesh` whose centroid satisfies `keep`.
template <typename Predicate>
std::vector<std::uint32_t> faces_where(const IndexedMesh& mesh, Predicate keep) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const Eigen::Vector3d c =
        (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    if (keep(c)) out.push_back(f);
  }
  return out;
}

/// Every face index of `mesh`.
inline std::vector<std::uint32_t> all_faces(const IndexedMesh& mesh) {
  return faces_where(mesh, [](const Eigen::Vector3d&) { return true; });
}

/// Shortest edge path (Dijkstra) between the vertices with the largest and smallest `axis`
/// coordinate, restricted to vertices with x ≥ −slack (one meridian arc of a sphere).
inline std::vector<MeshEdge> meridian_cut(const IndexedMesh& mesh, double fraction = 1.0) {
  const std::size_t n = mesh.positions.size();
  std::vector<std::vector<std::uint32_t>> adjacent(n);
  for (const Triangle& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      adjacent[t[k]].push_back(t[(k + 1) % 3]), adjacent[t[(k + 1) % 3]].push_back(t[k]);
  std::uint32_t top = 0, bottom = 0;
  for (std::uint32_t v = 0; v < n; ++v) {
    if (mesh.positions[v].z() > mesh.positions[top].z()) top = v;
    if (mesh.positions[v].z() < mesh.positions[bottom].z()) bottom = v;
  }
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<std::uint32_t> prev(n, UINT32_MAX);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[top] = 0;
  queue.push({0, top});
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (std::uint32_t w : adjacent[v]) {
      const double penalty = mesh.positions[w].x() < 0 ? 10.0 : 1.0;
      const double nd = d + penalty * (mesh.positions[v] - mesh.positions[w]).norm();
      if (nd < dist[w]) {
        dist[w] = nd;
        prev[w] = v;
        queue.push({nd, w});
      }
    }
  }
  std::vector<std::uint32_t> path;
  for (std::uint32_t v = bottom; v != UINT32_MAX; v = prev[v]) path.push_back(v);
  const std::size_t keep =
      std::max<std::size_t>(2, static_cast<std::size_t>(fraction * path.size()));
  path.resize(std::min(keep, path.size()));
  std::vector<MeshEdge> cut;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) cut.push_back({path[i], path[i + 1]});
  return cut;
}

}  // namespace flexcast::testing
