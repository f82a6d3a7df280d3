#pragma once
// Nearest triangle of a mesh to a point, through a uniform hash grid of the triangles' boxes
// searched ring by ring out to a radius. Used to snap rebuilt vertices back onto the input and
// to measure how far a repaired surface lies from it.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast::repair {

/// Closest point on a triangle (Ericson, Real-Time Collision Detection 5.1.5).
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// The nearest triangle found by ClosestTriangleGrid::closest.
struct ClosestHit {
  std::uint32_t face = UINT32_MAX;                  ///< UINT32_MAX: none within the radius
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< closest point on it, mm
  double distance_mm = std::numeric_limits<double>::infinity();  ///< distance to it
};

/// Hash grid over a mesh's triangles (the mesh must outlive it).
class ClosestTriangleGrid {
 public:
  /// Buckets the triangles in cubes of `cell_mm`.
  ClosestTriangleGrid(const IndexedMesh& mesh_mm, double cell_mm);
  /// The nearest triangle within `max_distance_mm` of `p_mm`; thread-safe.
  ClosestHit closest(const Eigen::Vector3d& p_mm, double max_distance_mm) const;

 private:
  std::int64_t key(std::int64_t i, std::int64_t j, std::int64_t k) const;
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const;
  void visit_cell(const Eigen::Vector3i& c, const Eigen::Vector3d& p, ClosestHit& best) const;

  const IndexedMesh& mesh_;
  double cell_mm_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells_;
};

/// Mean edge length of a mesh, mm (0 for an empty mesh).
double mean_edge_length_mm(const IndexedMesh& mesh);

}  // namespace flexcast::repair
