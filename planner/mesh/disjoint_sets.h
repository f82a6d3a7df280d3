#pragma once
// Union-find over 0..n-1, the one every stage uses (mesh components, pieces, patches).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace flexcast {

/// Union-find over indices with path halving; the smaller index is the root.
class DisjointSets {
 public:
  /// `n` singleton sets.
  explicit DisjointSets(std::size_t n);
  /// Root of `x`'s set.
  std::uint32_t find(std::uint32_t x);
  /// Joins the sets of `a` and `b`; the smaller of the two roots stays the root.
  void unite(std::uint32_t a, std::uint32_t b);

 private:
  std::vector<std::uint32_t> parent_;
};

}  // namespace flexcast
