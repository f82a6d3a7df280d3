#pragma once
// The packed key of an undirected mesh edge, for hash maps keyed by edges.

#include <algorithm>
#include <cstdint>

namespace flexcast {

/// Key of the undirected edge {a, b}: the smaller vertex index in the high 32 bits.
inline std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
}

}  // namespace flexcast
