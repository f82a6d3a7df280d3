#include "planner/check/self_intersection.h"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>

#include "planner/geometry/aabb_tree.h"
#include "planner/geometry/triangle_intersection.h"

namespace flexcast {
namespace {

/// Decides one candidate pair, using what the two triangles share.
bool pair_intersects(const IndexedMesh& mesh, const Triangle& a, const Triangle& b) {
  const auto& P = mesh.positions;
  int shared = 0, ia[3], ib[3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (a[i] == b[j]) {
        ia[shared] = i;
        ib[shared] = j;
        ++shared;
      }
  if (shared == 0) return triangles_meet({P[a[0]], P[a[1]], P[a[2]]}, {P[b[0]], P[b[1]], P[b[2]]});
  if (shared == 1) {
    const int i = ia[0], j = ib[0];
    return vertex_neighbours_meet(P[a[i]], P[a[(i + 1) % 3]], P[a[(i + 2) % 3]], P[b[(j + 1) % 3]],
                                  P[b[(j + 2) % 3]]);
  }
  if (shared == 2) {
    const int apex_a = 3 - ia[0] - ia[1], apex_b = 3 - ib[0] - ib[1];
    return edge_neighbours_overlap(P[a[ia[0]]], P[a[ia[1]]], P[a[apex_a]], P[b[apex_b]]);
  }
  return true;  // the same three vertices twice: the faces coincide
}

}  // namespace

SelfIntersectionResult find_self_intersections(const IndexedMesh& mesh,
                                               const std::vector<bool>& skip,
                                               const SelfIntersectionOptions& options) {
  std::vector<Box3> boxes(mesh.triangles.size());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const auto& P = mesh.positions;
    boxes[f].min = P[t[0]].cwiseMin(P[t[1]]).cwiseMin(P[t[2]]);
    boxes[f].max = P[t[0]].cwiseMax(P[t[1]]).cwiseMax(P[t[2]]);
  }
  const AabbTree tree(boxes);
  struct Local {
    std::size_t count = 0;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  };
  tbb::enumerable_thread_specific<Local> locals;
  tree.for_each_overlapping_pair([&](std::uint32_t i, std::uint32_t j) {
    if (skip[i] || skip[j]) return;
    if (!pair_intersects(mesh, mesh.triangles[i], mesh.triangles[j])) return;
    Local& local = locals.local();
    ++local.count;
    if (local.pairs.size() < options.max_pairs_kept) local.pairs.emplace_back(i, j);
  });
  SelfIntersectionResult result;
  for (Local& local : locals) {
    result.pair_count += local.count;
    result.pairs.insert(result.pairs.end(), local.pairs.begin(), local.pairs.end());
  }
  std::sort(result.pairs.begin(), result.pairs.end());
  if (result.pairs.size() > options.max_pairs_kept) result.pairs.resize(options.max_pairs_kept);
  return result;
}

}  // namespace flexcast
