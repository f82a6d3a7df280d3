#include "planner/geometry/aabb_tree.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_sort.h>

#include <algorithm>

namespace flexcast {
namespace {

constexpr std::uint32_t kLeafSize = 4;
constexpr int kParallelDepth = 10;  // traversal levels that spawn parallel tasks

}  // namespace

AabbTree::AabbTree(const std::vector<Box3>& boxes) : boxes_(boxes) {
  const auto n = static_cast<std::uint32_t>(boxes.size());
  if (n == 0) return;
  // Morton code of every box centre on a 2^21 grid per axis over the centres' bounds.
  Eigen::Vector3d lo = 0.5 * (boxes[0].min + boxes[0].max), hi = lo;
  for (const Box3& b : boxes) {
    const Eigen::Vector3d c = 0.5 * (b.min + b.max);
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(Eigen::Vector3d::Constant(1e-300));
  auto spread = [](std::uint64_t v) {  // insert two zero bits between the 21 low bits
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffull;
    v = (v | v << 16) & 0x1f0000ff0000ffull;
    v = (v | v << 8) & 0x100f00f00f00f00full;
    v = (v | v << 4) & 0x10c30c30c30c30c3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(n);
  tbb::parallel_for(std::uint32_t{0}, n, [&](std::uint32_t i) {
    const Eigen::Vector3d c =
        ((0.5 * (boxes[i].min + boxes[i].max) - lo).array() / extent.array()) * 2097151.0;
    keys[i] = {spread(static_cast<std::uint64_t>(c.x())) |
                   spread(static_cast<std::uint64_t>(c.y())) << 1 |
                   spread(static_cast<std::uint64_t>(c.z())) << 2,
               i};
  });
  tbb::parallel_sort(keys.begin(), keys.end());
  items_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) items_[i] = keys[i].second;
  nodes_.resize(nodes_for(n));
  build(0, 0, n, 0);
}

std::uint32_t AabbTree::nodes_for(std::uint32_t count) {
  if (count <= kLeafSize) return 1;
  return 1 + nodes_for(count / 2) + nodes_for(count - count / 2);
}

void AabbTree::build(std::uint32_t node, std::uint32_t begin, std::uint32_t end, int depth) {
  // Pre-order layout: the left child follows its parent, the right child follows the left subtree.
  Node& n = nodes_[node];
  if (end - begin <= kLeafSize) {
    n.first = begin;
    n.count = end - begin;
    n.box = boxes_[items_[begin]];
    for (std::uint32_t k = begin + 1; k < end; ++k) {
      n.box.min = n.box.min.cwiseMin(boxes_[items_[k]].min);
      n.box.max = n.box.max.cwiseMax(boxes_[items_[k]].max);
    }
    return;
  }
  const std::uint32_t mid = begin + (end - begin) / 2;
  const std::uint32_t left = node + 1, right = node + 1 + nodes_for(mid - begin);
  if (depth < kParallelDepth) {
    tbb::parallel_invoke([&] { build(left, begin, mid, depth + 1); },
                         [&] { build(right, mid, end, depth + 1); });
  } else {
    build(left, begin, mid, depth + 1);
    build(right, mid, end, depth + 1);
  }
  n.first = left;
  n.right = right;
  n.count = 0;
  n.box.min = nodes_[left].box.min.cwiseMin(nodes_[right].box.min);
  n.box.max = nodes_[left].box.max.cwiseMax(nodes_[right].box.max);
}

void AabbTree::for_each_overlapping_pair(
    const std::function<void(std::uint32_t, std::uint32_t)>& visit) const {
  if (!nodes_.empty()) self_pairs(0, 0, visit);
}

void AabbTree::self_pairs(std::uint32_t node, int depth,
                          const std::function<void(std::uint32_t, std::uint32_t)>& visit) const {
  const Node& n = nodes_[node];
  if (n.count) {
    for (std::uint32_t i = n.first; i < n.first + n.count; ++i)
      for (std::uint32_t j = i + 1; j < n.first + n.count; ++j)
        if (boxes_[items_[i]].overlaps(boxes_[items_[j]]))
          visit(std::min(items_[i], items_[j]), std::max(items_[i], items_[j]));
    return;
  }
  if (depth < kParallelDepth) {
    tbb::parallel_invoke([&] { self_pairs(n.first, depth + 1, visit); },
                         [&] { self_pairs(n.right, depth + 1, visit); },
                         [&] { cross_pairs(n.first, n.right, depth + 1, visit); });
  } else {
    self_pairs(n.first, depth + 1, visit);
    self_pairs(n.right, depth + 1, visit);
    cross_pairs(n.first, n.right, depth + 1, visit);
  }
}

void AabbTree::cross_pairs(std::uint32_t a, std::uint32_t b, int depth,
                           const std::function<void(std::uint32_t, std::uint32_t)>& visit) const {
  const Node& na = nodes_[a];
  const Node& nb = nodes_[b];
  if (!na.box.overlaps(nb.box)) return;
  if (na.count && nb.count) {
    for (std::uint32_t i = na.first; i < na.first + na.count; ++i)
      for (std::uint32_t j = nb.first; j < nb.first + nb.count; ++j)
        if (boxes_[items_[i]].overlaps(boxes_[items_[j]]))
          visit(std::min(items_[i], items_[j]), std::max(items_[i], items_[j]));
    return;
  }
  // Descend into the inner node with the larger box (or the only inner one).
  const bool split_a =
      !na.count && (nb.count || (na.box.max - na.box.min).sum() >= (nb.box.max - nb.box.min).sum());
  const std::uint32_t c0 = split_a ? na.first : nb.first;
  const std::uint32_t c1 = split_a ? na.right : nb.right;
  const std::uint32_t other = split_a ? b : a;
  if (depth < kParallelDepth) {
    tbb::parallel_invoke([&] { cross_pairs(c0, other, depth + 1, visit); },
                         [&] { cross_pairs(c1, other, depth + 1, visit); });
  } else {
    cross_pairs(c0, other, depth + 1, visit);
    cross_pairs(c1, other, depth + 1, visit);
  }
}

}  // namespace flexcast
