#include "planner/unfolder/cut_graph.h"

#include <algorithm>
#include <string>
#include <unordered_map>

#include "planner/errors.h"
#include "planner/mesh/edge_key.h"
#include "planner/patchgen/face_graph.h"
#include "planner/patchgen/patch_boundaries.h"

namespace flexcast {
CutGraph build_cut_graph(const IndexedMesh& mesh, const std::vector<std::int32_t>& patch_of_face) {
  if (patch_of_face.size() != mesh.triangles.size())
    throw InvalidMesh("patch layout has " + std::to_string(patch_of_face.size()) +
                      " face labels for " + std::to_string(mesh.triangles.size()) + " faces");
  // PatchGen's boundary polylines are the candidate cuts; add the faces on both sides of each edge.
  const FaceGraph faces = build_face_graph(mesh);
  std::unordered_map<std::uint64_t, std::array<std::uint32_t, 2>> faces_of_edge;
  for (std::uint32_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t other = faces.neighbour[f][k];
      if (other < 0)
        throw InvalidMesh("face " + std::to_string(f) +
                          ": boundary edge; the cast surface must be closed");
      if (patch_of_face[f] != patch_of_face[other])
        faces_of_edge[edge_key(mesh.triangles[f][k], mesh.triangles[f][(k + 1) % 3])] = {
            std::min(f, static_cast<std::uint32_t>(other)),
            std::max(f, static_cast<std::uint32_t>(other))};
    }
  CutGraph graph;
  for (const PatchBoundary& boundary : patch_boundaries(mesh, faces, patch_of_face)) {
    CutPolyline line;
    line.patches = boundary.patches;
    line.vertices = boundary.vertices;
    line.length_mm = boundary.length_mm;
    for (std::size_t i = 0; i + 1 < line.vertices.size(); ++i) {
      const std::uint32_t a = line.vertices[i], b = line.vertices[i + 1];
      line.edges.push_back({std::min(a, b), std::max(a, b)});
      line.edge_faces.push_back(faces_of_edge.at(edge_key(a, b)));
      line.side_faces.insert(line.side_faces.end(), line.edge_faces.back().begin(),
                             line.edge_faces.back().end());
    }
    std::sort(line.side_faces.begin(), line.side_faces.end());
    line.side_faces.erase(std::unique(line.side_faces.begin(), line.side_faces.end()),
                          line.side_faces.end());
    graph.total_length_mm += line.length_mm;
    graph.polylines.push_back(std::move(line));
  }
  return graph;
}

}  // namespace flexcast
