#include "planner/repair/closest_triangle.h"

#include <algorithm>
#include <cmath>

namespace flexcast::repair {

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denominator = va + vb + vc;
  if (!(denominator > 0)) return a;  // a degenerate triangle: its first corner stands for it
  return a + ab * (vb / denominator) + ac * (vc / denominator);
}

ClosestTriangleGrid::ClosestTriangleGrid(const IndexedMesh& mesh_mm, double cell_mm)
    : mesh_(mesh_mm), cell_mm_(cell_mm) {
  for (std::uint32_t f = 0; f < mesh_.triangles.size(); ++f) {
    const Triangle& t = mesh_.triangles[f];
    const auto& P = mesh_.positions;
    const Eigen::Vector3i lo = cell_of(P[t[0]].cwiseMin(P[t[1]]).cwiseMin(P[t[2]]));
    const Eigen::Vector3i hi = cell_of(P[t[0]].cwiseMax(P[t[1]]).cwiseMax(P[t[2]]));
    for (int i = lo.x(); i <= hi.x(); ++i)
      for (int j = lo.y(); j <= hi.y(); ++j)
        for (int k = lo.z(); k <= hi.z(); ++k) cells_[key(i, j, k)].push_back(f);
  }
}

std::int64_t ClosestTriangleGrid::key(std::int64_t i, std::int64_t j, std::int64_t k) const {
  return (i & 0x1fffff) | ((j & 0x1fffff) << 21) | ((k & 0x1fffff) << 42);
}

Eigen::Vector3i ClosestTriangleGrid::cell_of(const Eigen::Vector3d& p) const {
  return (p / cell_mm_).array().floor().cast<int>().matrix();
}

void ClosestTriangleGrid::visit_cell(const Eigen::Vector3i& c, const Eigen::Vector3d& p,
                                     ClosestHit& best) const {
  const auto it = cells_.find(key(c.x(), c.y(), c.z()));
  if (it == cells_.end()) return;
  for (std::uint32_t f : it->second) {
    const Triangle& t = mesh_.triangles[f];
    const Eigen::Vector3d q = closest_point_on_triangle(
        p, mesh_.positions[t[0]], mesh_.positions[t[1]], mesh_.positions[t[2]]);
    const double d = (q - p).norm();
    if (d < best.distance_mm || (d == best.distance_mm && f < best.face)) best = {f, q, d};
  }
}

ClosestHit ClosestTriangleGrid::closest(const Eigen::Vector3d& p_mm, double max_distance_mm) const {
  ClosestHit best;
  const Eigen::Vector3i centre = cell_of(p_mm);
  const int rings = static_cast<int>(std::ceil(max_distance_mm / cell_mm_)) + 1;
  for (int r = 0; r <= rings; ++r) {
    for (int i = -r; i <= r; ++i)
      for (int j = -r; j <= r; ++j)
        for (int k = -r; k <= r; ++k) {
          if (std::max({std::abs(i), std::abs(j), std::abs(k)}) != r) continue;
          visit_cell(centre + Eigen::Vector3i(i, j, k), p_mm, best);
        }
    // Cells of ring r + 1 lie at least r cells away from any point of the centre cell.
    if (best.distance_mm <= r * cell_mm_) break;
  }
  if (best.distance_mm > max_distance_mm) best = {};
  return best;
}

double mean_edge_length_mm(const IndexedMesh& mesh) {
  double sum = 0;
  for (const Triangle& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      sum += (mesh.positions[t[(k + 1) % 3]] - mesh.positions[t[k]]).norm();
  return mesh.triangles.empty() ? 0 : sum / (3.0 * static_cast<double>(mesh.triangles.size()));
}

}  // namespace flexcast::repair
