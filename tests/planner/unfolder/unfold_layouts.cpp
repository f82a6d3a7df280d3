#include "tests/planner/unfolder/unfold_layouts.h"

#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <set>

namespace flexcast::testing {

std::vector<std::int32_t> nearest_direction_patches(
    const IndexedMesh& mesh, const std::vector<Eigen::Vector3d>& directions,
    const std::vector<std::int32_t>& label_of_direction) {
  const BoundingBox box = bounding_box(mesh);
  const Eigen::Vector3d centre = 0.5 * (box.min + box.max);
  std::vector<std::int32_t> patch(mesh.triangles.size());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const Eigen::Vector3d c =
        ((mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0 - centre)
            .normalized();
    std::size_t best = 0;
    for (std::size_t d = 1; d < directions.size(); ++d)
      if (c.dot(directions[d]) > c.dot(directions[best])) best = d;
    patch[f] = label_of_direction[best];
  }
  return patch;
}

std::vector<std::int32_t> direction_patches(const IndexedMesh& mesh, int count) {
  std::vector<Eigen::Vector3d> directions;
  std::vector<std::int32_t> labels;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / count, r = std::sqrt(1 - z * z);
    directions.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
    labels.push_back(i);
  }
  return nearest_direction_patches(mesh, directions, labels);
}

std::vector<std::int32_t> close_junction_patches(const IndexedMesh& sphere, bool pinch,
                                                 double closer_deg) {
  const double elevation = std::numbers::pi / 4, closer = closer_deg * std::numbers::pi / 180;
  std::vector<Eigen::Vector3d> directions;
  for (int k = 0; k < 4; ++k) {
    const double azimuth = k * std::numbers::pi / 2, e = elevation + (k % 2 ? closer : 0);
    directions.emplace_back(std::cos(e) * std::cos(azimuth), std::cos(e) * std::sin(azimuth),
                            std::sin(e));
  }
  directions.emplace_back(0, 0, -1);
  return nearest_direction_patches(sphere, directions, {0, 1, pinch ? 0 : 2, 3, 4});
}

std::uint32_t polyline_between(const CutGraph& graph, std::array<std::int32_t, 2> patches) {
  std::uint32_t k = 0;
  while (k < graph.polylines.size() && graph.polylines[k].patches != patches) ++k;
  return k;
}

std::vector<std::int32_t> torus_grid_patches(int ring, int tube, int ring_sectors,
                                             int tube_sectors) {
  std::vector<std::int32_t> patch;
  for (int i = 0; i < ring; ++i)
    for (int j = 0; j < tube; ++j)
      for (int k = 0; k < 2; ++k)
        patch.push_back((i * ring_sectors / ring) * tube_sectors + (j * tube_sectors / tube));
  return patch;
}

int genus_with_boundary(const IndexedMesh& mesh) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (const Triangle& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++uses[std::minmax(t[k], t[(k + 1) % 3])];
  std::vector<std::uint32_t> parent(mesh.positions.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::set<std::uint32_t> boundary_vertices;
  for (const auto& [edge, count] : uses)
    if (count == 1) {
      parent[find(edge.first)] = find(edge.second);
      boundary_vertices.insert(edge.first);
      boundary_vertices.insert(edge.second);
    }
  std::set<std::uint32_t> loops;
  for (std::uint32_t v : boundary_vertices) loops.insert(find(v));
  const long chi = static_cast<long>(mesh.positions.size()) - static_cast<long>(uses.size()) +
                   static_cast<long>(mesh.triangles.size());
  return static_cast<int>((2 - chi - static_cast<long>(loops.size())) / 2);
}

}  // namespace flexcast::testing
