#include "planner/extraction/mold_piece.h"

#include <algorithm>
#include <numeric>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "planner/errors.h"
#include "planner/mesh/disjoint_sets.h"
#include "planner/mesh/edge_key.h"

namespace flexcast {

MoldPiece make_mold_piece(const IndexedMesh& surface, const std::vector<std::uint32_t>& faces,
                          const std::vector<MeshEdge>& cut_edges) {
  const std::size_t n = faces.size();
  for (std::size_t i = 0; i < n; ++i)
    if (faces[i] >= surface.triangles.size())
      throw UsageError("mold piece face " + std::to_string(faces[i]) + " (entry " +
                       std::to_string(i) + ") is out of range; the surface has " +
                       std::to_string(surface.triangles.size()) + " faces");
  std::unordered_set<std::uint64_t> cuts;
  for (const MeshEdge& e : cut_edges) cuts.insert(edge_key(e[0], e[1]));

  // Corners (piece face i, corner k) are glued across every shared edge that is not a cut; each
  // glued class becomes one piece vertex, which splits vertices along cuts and at pinch points.
  DisjointSets corners(3 * n);
  std::unordered_map<std::uint64_t, std::uint32_t> first_side;
  for (std::uint32_t i = 0; i < n; ++i) {
    const Triangle& t = surface.triangles[faces[i]];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      const std::uint64_t key = edge_key(a, b);
      if (cuts.count(key)) continue;
      auto [it, inserted] = first_side.try_emplace(key, i);
      if (inserted) continue;
      const std::uint32_t j = it->second;
      const Triangle& s = surface.triangles[faces[j]];
      // Match corners by the surface vertex they carry.
      for (int c = 0; c < 3; ++c) {
        if (s[c] == a) corners.unite(3 * i + k, 3 * j + c);
        if (s[c] == b) corners.unite(3 * i + (k + 1) % 3, 3 * j + c);
      }
    }
  }
  MoldPiece piece;
  piece.source_face = faces;
  piece.mesh.triangles.resize(n);
  std::unordered_map<std::uint32_t, std::uint32_t> vertex_of_class;
  for (std::uint32_t i = 0; i < n; ++i) {
    const Triangle& t = surface.triangles[faces[i]];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t cls = corners.find(3 * i + k);
      auto [it, inserted] =
          vertex_of_class.try_emplace(cls, static_cast<std::uint32_t>(piece.mesh.positions.size()));
      if (inserted) {
        piece.mesh.positions.push_back(surface.positions[t[k]]);
        piece.source_vertex.push_back(t[k]);
      }
      piece.mesh.triangles[i][k] = it->second;
    }
  }
  return piece;
}

}  // namespace flexcast
