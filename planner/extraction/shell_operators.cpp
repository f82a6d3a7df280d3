#include "planner/extraction/shell_operators.h"
#include "planner/mesh/edge_key.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace flexcast {

double clamped_cotangent(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double sine = a.cross(b).norm();
  const double cosine = a.dot(b);
  if (sine < 1e-300) return cosine >= 0 ? 1e3 : -1e3;
  return std::clamp(cosine / sine, -1e3, 1e3);
}

ShellOperators build_shell_operators(const IndexedMesh& mesh) {
  ShellOperators ops;
  const std::size_t n = mesh.positions.size();
  ops.vertex_area_mm2.assign(n, 0.0);
  ops.border_vertex.assign(n, 0);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(mesh.triangles.size() * 12);
  std::unordered_map<std::uint64_t, int> edge_use;
  double edge_sum = 0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d& p0 = mesh.positions[t[0]];
    const Eigen::Vector3d& p1 = mesh.positions[t[1]];
    const Eigen::Vector3d& p2 = mesh.positions[t[2]];
    const double area = 0.5 * (p1 - p0).cross(p2 - p0).norm();
    for (int k = 0; k < 3; ++k) {
      ops.vertex_area_mm2[t[k]] += area / 3.0;
      const std::uint32_t i = t[(k + 1) % 3], j = t[(k + 2) % 3];
      const Eigen::Vector3d& o = mesh.positions[t[k]];
      const double w = 0.5 * clamped_cotangent(mesh.positions[i] - o, mesh.positions[j] - o);
      triplets.emplace_back(i, j, -w);
      triplets.emplace_back(j, i, -w);
      triplets.emplace_back(i, i, w);
      triplets.emplace_back(j, j, w);
      ++edge_use[edge_key(i, j)];
    }
  }
  for (const auto& [key, uses] : edge_use) {
    const auto a = static_cast<std::uint32_t>(key >> 32), b = static_cast<std::uint32_t>(key);
    edge_sum += (mesh.positions[a] - mesh.positions[b]).norm();
    if (uses == 1) ops.border_vertex[a] = ops.border_vertex[b] = 1;
  }
  ops.mean_edge_mm = edge_use.empty() ? 0 : edge_sum / edge_use.size();
  ops.border_vertex_count =
      static_cast<std::size_t>(std::count(ops.border_vertex.begin(), ops.border_vertex.end(), 1));
  ops.laplacian.resize(n, n);
  ops.laplacian.setFromTriplets(triplets.begin(), triplets.end());
  return ops;
}

}  // namespace flexcast
