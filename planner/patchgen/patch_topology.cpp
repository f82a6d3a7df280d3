#include "planner/patchgen/patch_topology.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <queue>
#include <set>
#include <tuple>

namespace flexcast {

std::size_t label_count(const std::vector<std::int32_t>& labels) {
  std::int32_t top = -1;
  for (std::int32_t l : labels) top = std::max(top, l);
  return static_cast<std::size_t>(top + 1);
}

namespace {

// Splits `faces` (one patch) into two geodesic Voronoi halves seeded at two far-apart faces;
// returns the faces that move to the new patch (empty if the patch cannot be split).
std::vector<std::uint32_t> split_in_two(const FaceGraph& graph, std::vector<std::uint32_t>& faces,
                                        std::vector<char>& allowed) {
  if (faces.size() < 2) return {};
  for (std::uint32_t f : faces) allowed[f] = 1;
  // Two seeds: a face farthest from the first face, then the face farthest from that one.
  const std::vector<std::uint32_t> probe = farthest_face_seeds(graph, 2, allowed);
  std::vector<std::uint32_t> seeds{probe.back()};
  const DualDistanceResult from = dual_distance(graph, seeds, allowed);
  std::uint32_t far = seeds[0];
  for (std::uint32_t f : faces)
    if (std::isfinite(from.distance_mm[f]) && from.distance_mm[f] > from.distance_mm[far]) far = f;
  if (far == seeds[0]) far = faces.front() == seeds[0] ? faces.back() : faces.front();
  seeds.push_back(far);
  const DualDistanceResult halves = dual_distance(graph, seeds, allowed);
  std::vector<std::uint32_t> keep, moved;
  for (std::uint32_t f : faces) {
    allowed[f] = 0;
    // Faces unreachable from both seeds (another component) go with the new half.
    if (halves.nearest[f] == 0)
      keep.push_back(f);
    else
      moved.push_back(f);
  }
  if (keep.empty() || moved.empty()) return {};
  faces = std::move(keep);
  return moved;
}

}  // namespace

std::size_t split_into_disks_in_place(const IndexedMesh& mesh, const FaceGraph& graph,
                                      std::vector<std::int32_t>& labels) {
  const std::size_t nf = labels.size();
  std::int32_t next = static_cast<std::int32_t>(label_count(labels));
  std::vector<std::vector<std::uint32_t>> members(next);
  for (std::uint32_t f = 0; f < nf; ++f) members[labels[f]].push_back(f);
  std::deque<std::int32_t> todo;
  for (std::int32_t l = 0; l < next; ++l) todo.push_back(l);
  std::size_t splits = 0;
  std::vector<char> allowed(nf, 0);
  while (!todo.empty()) {
    const std::int32_t l = todo.front();
    todo.pop_front();
    if (members[l].size() <= 1 || is_topological_disk(mesh, graph, members[l])) continue;
    std::vector<std::uint32_t> moved = split_in_two(graph, members[l], allowed);
    if (moved.empty()) continue;
    for (std::uint32_t f : moved) labels[f] = next;
    members.push_back(std::move(moved));
    todo.push_back(l);
    todo.push_back(next);
    ++next;
    ++splits;
  }
  return splits;
}

std::int32_t split_patch_in_two_in_place(const FaceGraph& graph, std::vector<std::int32_t>& labels,
                                         std::int32_t label) {
  std::vector<std::uint32_t> faces = faces_labelled(labels, label);
  std::vector<char> allowed(labels.size(), 0);
  const std::vector<std::uint32_t> moved = split_in_two(graph, faces, allowed);
  if (moved.empty()) return -1;
  const auto next = static_cast<std::int32_t>(label_count(labels));
  for (std::uint32_t f : moved) labels[f] = next;
  return next;
}

std::size_t merge_similar_patches_in_place(const IndexedMesh& mesh, const FaceGraph& graph,
                                           std::vector<std::int32_t>& labels,
                                           double max_angle_rad) {
  const std::size_t nf = labels.size();
  const std::size_t count = label_count(labels);
  std::vector<std::vector<std::uint32_t>> members(count);
  std::vector<Eigen::Vector3d> normal_sum(count, Eigen::Vector3d::Zero());
  std::vector<std::set<std::int32_t>> adjacent(count);
  std::vector<int> version(count, 0);
  std::vector<char> alive(count, 1);
  for (std::uint32_t f = 0; f < nf; ++f) {
    members[labels[f]].push_back(f);
    normal_sum[labels[f]] += graph.area_mm2[f] * graph.normal[f];
    for (std::int32_t g : graph.neighbour[f])
      if (g >= 0 && labels[g] != labels[f]) adjacent[labels[f]].insert(labels[g]);
  }
  auto angle = [&](std::int32_t a, std::int32_t b) {
    const Eigen::Vector3d na = normal_sum[a].normalized(), nb = normal_sum[b].normalized();
    return std::atan2(na.cross(nb).norm(), na.dot(nb));
  };
  using Item = std::tuple<double, std::int32_t, std::int32_t, int, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  auto push = [&](std::int32_t a, std::int32_t b) {
    if (a > b) std::swap(a, b);
    const double t = angle(a, b);
    if (t < max_angle_rad) queue.push({t, a, b, version[a], version[b]});
  };
  for (std::int32_t a = 0; a < static_cast<std::int32_t>(count); ++a)
    for (std::int32_t b : adjacent[a])
      if (a < b) push(a, b);
  std::size_t merges = 0;
  while (!queue.empty()) {
    const auto [t, a, b, va, vb] = queue.top();
    queue.pop();
    if (!alive[a] || !alive[b] || version[a] != va || version[b] != vb) continue;
    std::vector<std::uint32_t> merged = members[a];
    merged.insert(merged.end(), members[b].begin(), members[b].end());
    if (!is_topological_disk(mesh, graph, merged)) continue;
    // The larger patch absorbs the smaller one.
    const std::int32_t keep = members[a].size() >= members[b].size() ? a : b;
    const std::int32_t gone = keep == a ? b : a;
    for (std::uint32_t f : members[gone]) labels[f] = keep;
    members[keep] = std::move(merged);
    members[gone].clear();
    normal_sum[keep] += normal_sum[gone];
    alive[gone] = 0;
    ++version[keep];
    for (std::int32_t n : adjacent[gone]) {
      adjacent[n].erase(gone);
      if (n != keep) {
        adjacent[n].insert(keep);
        adjacent[keep].insert(n);
      }
    }
    adjacent[keep].erase(gone);
    adjacent[gone].clear();
    for (std::int32_t n : adjacent[keep]) push(keep, n);
    ++merges;
  }
  // Renumber 0..k-1 in order of first face.
  std::vector<std::int32_t> remap(count, -1);
  std::int32_t next = 0;
  for (std::int32_t& l : labels) {
    if (remap[l] < 0) remap[l] = next++;
    l = remap[l];
  }
  return merges;
}

}  // namespace flexcast
