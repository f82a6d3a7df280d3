#include <cstring>
#include <unordered_map>

#include "planner/io/format_parsers.h"

namespace flexcast::io {
namespace {

struct PositionKey {
  std::uint64_t bits[3];
  bool operator==(const PositionKey& o) const {
    return bits[0] == o.bits[0] && bits[1] == o.bits[1] && bits[2] == o.bits[2];
  }
};

struct PositionHash {
  std::size_t operator()(const PositionKey& k) const {
    std::uint64_t h = k.bits[0] * 0x9E3779B97F4A7C15ull;
    h ^= (k.bits[1] + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2));
    h ^= (k.bits[2] + 0x85EBCA77C2B2AE63ull + (h << 6) + (h >> 2));
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

PositionKey key_of(const Eigen::Vector3d& p) {
  PositionKey key;
  for (int i = 0; i < 3; ++i) {
    double v = p[i] == 0.0 ? 0.0 : p[i];  // -0 and +0 are the same point
    std::memcpy(&key.bits[i], &v, sizeof v);
  }
  return key;
}

}  // namespace

IndexedMesh weld_triangle_soup(const std::vector<Eigen::Vector3d>& corners, std::size_t* merged) {
  IndexedMesh mesh;
  std::unordered_map<PositionKey, std::uint32_t, PositionHash> index_of;
  index_of.reserve(corners.size() / 2);
  mesh.triangles.resize(corners.size() / 3);
  mesh.positions.reserve(corners.size() / 5);
  for (std::size_t c = 0; c < corners.size(); ++c) {
    auto [it, inserted] =
        index_of.try_emplace(key_of(corners[c]), static_cast<std::uint32_t>(mesh.positions.size()));
    if (inserted) mesh.positions.push_back(corners[c]);
    mesh.triangles[c / 3][c % 3] = it->second;
  }
  if (merged) *merged = corners.size() - mesh.positions.size();
  return mesh;
}

}  // namespace flexcast::io
