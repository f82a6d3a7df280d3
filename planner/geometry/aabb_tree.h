#pragma once
// A bounding-volume hierarchy of axis-aligned boxes, used to find every pair of triangles whose
// boxes overlap without testing all pairs. Built as a linear BVH: boxes sorted along a Morton
// curve of their centres, then split in halves, in parallel (TBB).

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

namespace flexcast {

/// Closed axis-aligned box in double precision.
struct Box3 {
  Eigen::Vector3d min;  ///< lowest corner
  Eigen::Vector3d max;  ///< highest corner
  /// True if the closed boxes share at least one point.
  bool overlaps(const Box3& o) const {
    return (min.array() <= o.max.array()).all() && (o.min.array() <= max.array()).all();
  }
};

/// Static BVH over a set of boxes, identified by their index in the input.
class AabbTree {
 public:
  /// Builds the tree over `boxes` (at most 4 boxes per leaf).
  explicit AabbTree(const std::vector<Box3>& boxes);

  /// Calls `visit(i, j)` once for every pair i < j of overlapping boxes, from several threads
  /// at once (TBB); `visit` must be thread-safe.
  void for_each_overlapping_pair(
      const std::function<void(std::uint32_t, std::uint32_t)>& visit) const;

 private:
  struct Node {
    Box3 box;
    std::uint32_t first = 0;  // leaf: first item in items_; inner: index of the left child
    std::uint32_t right = 0;  // inner: index of the right child
    std::uint32_t count = 0;  // leaf: item count; inner: 0
  };
  void build(std::uint32_t node, std::uint32_t begin, std::uint32_t end, int depth);
  static std::uint32_t nodes_for(std::uint32_t count);
  void self_pairs(std::uint32_t node, int depth,
                  const std::function<void(std::uint32_t, std::uint32_t)>& visit) const;
  void cross_pairs(std::uint32_t a, std::uint32_t b, int depth,
                   const std::function<void(std::uint32_t, std::uint32_t)>& visit) const;

  std::vector<Box3> boxes_;
  std::vector<std::uint32_t> items_;
  std::vector<Node> nodes_;
};

}  // namespace flexcast
