#pragma once
// Finds pairs of triangles that intersect, exactly: a BVH proposes the pairs whose boxes overlap
// and the exact predicates decide. Triangles sharing an edge or a vertex count only if they meet
// beyond what they share.

#include <cstdint>
#include <utility>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Options of find_self_intersections.
struct SelfIntersectionOptions {
  std::size_t max_pairs_kept = 10000;  ///< intersecting pairs stored (all are counted)
};

/// Intersecting triangle pairs, sorted, with their total count.
struct SelfIntersectionResult {
  std::size_t pair_count = 0;                                  ///< all intersecting pairs
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;  ///< the first pairs (i < j), sorted
};

/// Intersecting pairs among the triangles whose `skip` flag is false (degenerate ones are skipped).
SelfIntersectionResult find_self_intersections(const IndexedMesh& mesh,
                                               const std::vector<bool>& skip,
                                               const SelfIntersectionOptions& options = {});

}  // namespace flexcast
