#pragma once
// Small geometric helpers shared inside planner/moldgen (not part of the folder's public surface):
// a hash grid of primitive ids, boxes around segments, and point-to-segment and point-to-triangle
// distances.

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "planner/geometry/aabb_tree.h"

namespace flexcast::mold_detail {

/// Uniform hash grid of primitive ids by bounding box, to find the few primitives near a point.
class PrimitiveGrid {
 public:
  /// An empty grid with cubic cells of `cell_mm`.
  explicit PrimitiveGrid(double cell_mm) : cell_(cell_mm) {}
  /// Registers primitive `id` in every cell its box touches.
  void insert(const Box3& box, std::uint32_t id);
  /// Ids registered in the cell holding `p` (nullptr when none).
  const std::vector<std::uint32_t>* near(const Eigen::Vector3d& p) const;

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const;
  static std::int64_t key(int x, int y, int z);
  double cell_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells_;
};

/// `b` grown by `r_mm` on every side.
Box3 inflate(Box3 b, double r_mm);

/// Box of segment [a, b] grown by `r_mm`.
Box3 segment_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r_mm);

/// Distance from `p` to segment [a, b], mm.
double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b);

/// Closest point of triangle (a, b, c) to `p`, with its barycentric weights of a, b, c.
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                    Eigen::Vector3d* weights);

}  // namespace flexcast::mold_detail
