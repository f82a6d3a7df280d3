#include "planner/report/viewer_mesh.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <unordered_map>

namespace flexcast {
namespace {

IndexedMesh cluster(const IndexedMesh& mesh, const BoundingBox& box, double cell_mm) {
  std::unordered_map<std::uint64_t, std::uint32_t> cell_vertex;
  std::vector<Eigen::Vector3d> sum;
  std::vector<double> count;
  std::vector<std::uint32_t> vertex_of(mesh.positions.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3d c = ((mesh.positions[i] - box.min) / cell_mm).array().floor();
    const std::uint64_t key = (static_cast<std::uint64_t>(c.x()) << 42) ^
                              (static_cast<std::uint64_t>(c.y()) << 21) ^
                              static_cast<std::uint64_t>(c.z());
    const auto [it, inserted] =
        cell_vertex.try_emplace(key, static_cast<std::uint32_t>(sum.size()));
    if (inserted) sum.emplace_back(0, 0, 0), count.push_back(0);
    sum[it->second] += mesh.positions[i];
    count[it->second] += 1;
    vertex_of[i] = it->second;
  }
  IndexedMesh out;
  for (std::size_t v = 0; v < sum.size(); ++v) out.positions.push_back(sum[v] / count[v]);
  std::set<std::array<std::uint32_t, 3>> seen;
  for (const Triangle& t : mesh.triangles) {
    const Triangle u{vertex_of[t[0]], vertex_of[t[1]], vertex_of[t[2]]};
    if (u[0] == u[1] || u[1] == u[2] || u[0] == u[2]) continue;
    // Rotate so the smallest index leads: the same triangle twice (a collapsed sliver pair) once.
    const int lead = static_cast<int>(std::min_element(u.begin(), u.end()) - u.begin());
    const Triangle key{u[lead], u[(lead + 1) % 3], u[(lead + 2) % 3]};
    if (seen.insert(key).second) out.triangles.push_back(u);
  }
  return out;
}

}  // namespace

IndexedMesh decimate_for_viewer(const IndexedMesh& mesh, std::size_t max_triangles) {
  if (mesh.triangles.size() <= max_triangles || mesh.positions.empty()) return mesh;
  const BoundingBox box = bounding_box(mesh);
  // A surface clustered at cell c keeps about area / c² vertices and twice as many triangles:
  // start there and coarsen by 1.25× until the budget is met.
  double area_mm2 = 0;
  for (const Triangle& t : mesh.triangles)
    area_mm2 += 0.5 * (mesh.positions[t[1]] - mesh.positions[t[0]])
                          .cross(mesh.positions[t[2]] - mesh.positions[t[0]])
                          .norm();
  double cell = std::max(std::sqrt(2 * area_mm2 / std::max<std::size_t>(max_triangles, 1)),
                         1e-6 * box.size().norm());
  IndexedMesh out = cluster(mesh, box, cell);
  for (int i = 0; i < 30 && out.triangles.size() > max_triangles; ++i)
    out = cluster(mesh, box, cell *= 1.25);
  return out;
}

}  // namespace flexcast
