#include "planner/repair/face_adjacency.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <numeric>

namespace flexcast::repair {
namespace {

struct DirectedEdge {
  std::uint32_t lo, hi, slot;  // slot = 3 * face + corner
  bool forward;                // runs lo → hi
};

}  // namespace

FaceAdjacency build_face_adjacency(const IndexedMesh& mesh) {
  const std::size_t F = mesh.triangles.size();
  std::vector<DirectedEdge> edges(3 * F);
  for (std::uint32_t f = 0; f < F; ++f)
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint32_t a = mesh.triangles[f][k], b = mesh.triangles[f][(k + 1) % 3];
      edges[3 * f + k] = {std::min(a, b), std::max(a, b), 3 * f + k, a < b};
    }
  tbb::parallel_sort(edges.begin(), edges.end(), [](const DirectedEdge& x, const DirectedEdge& y) {
    return x.lo != y.lo ? x.lo < y.lo : (x.hi != y.hi ? x.hi < y.hi : x.slot < y.slot);
  });
  FaceAdjacency adjacency{std::vector<std::uint32_t>(3 * F, kNoFace),
                          std::vector<std::uint8_t>(3 * F, 0),
                          std::vector<std::uint32_t>(3 * F, 0)};
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    for (std::size_t k = i; k < j; ++k)
      adjacency.uses[edges[k].slot] = static_cast<std::uint32_t>(j - i);
    if (j - i == 2 && edges[i].lo != edges[i].hi) {
      const DirectedEdge &e = edges[i], &g = edges[i + 1];
      adjacency.across[e.slot] = g.slot / 3;
      adjacency.across[g.slot] = e.slot / 3;
      adjacency.same_direction[e.slot] = adjacency.same_direction[g.slot] = e.forward == g.forward;
    }
    i = j;
  }
  return adjacency;
}

void keep_faces_in_place(IndexedMesh& mesh, const std::vector<std::uint8_t>& keep,
                         std::vector<std::uint8_t>* flags) {
  std::size_t out = 0;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    if (!keep[f]) continue;
    mesh.triangles[out] = mesh.triangles[f];
    if (flags) (*flags)[out] = (*flags)[f];
    ++out;
  }
  mesh.triangles.resize(out);
  if (flags) flags->resize(out);
  std::vector<std::uint32_t> new_index(mesh.positions.size(), kNoFace);
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(mesh.positions.size());
  for (Triangle& t : mesh.triangles)
    for (std::uint32_t& v : t) {
      if (new_index[v] == kNoFace) {
        new_index[v] = static_cast<std::uint32_t>(positions.size());
        positions.push_back(mesh.positions[v]);
      }
      v = new_index[v];
    }
  mesh.positions = std::move(positions);
}

}  // namespace flexcast::repair
