#pragma once
// Edge adjacency of a triangle soup that may hold any defect (the repair stage's view of an
// IndexedMesh): for every face edge, how many faces use it and, when exactly two do, the face
// across and whether both run the same way.

#include <cstdint>
#include <vector>

#include "planner/mesh/disjoint_sets.h"
#include "planner/mesh/indexed_mesh.h"
#include "planner/mesh/mesh_components.h"

namespace flexcast::repair {

/// "No face" in FaceAdjacency::across.
constexpr std::uint32_t kNoFace = UINT32_MAX;

/// Per face edge k of face f (edge t[k] → t[k+1]), at index 3f + k.
struct FaceAdjacency {
  std::vector<std::uint32_t> across;  ///< the other face when exactly two faces use the edge
  std::vector<std::uint8_t>
      same_direction;               ///< 1 when that face runs the edge the same way (a flip)
  std::vector<std::uint32_t> uses;  ///< how many faces use the undirected edge
};

/// Builds the adjacency; faces with a repeated index are included as they are.
FaceAdjacency build_face_adjacency(const IndexedMesh& mesh);

/// Drops faces whose `keep` entry is 0 and the vertices no face uses any more, in place; `flags`
/// (one per face, may be null) follows the faces.
void keep_faces_in_place(IndexedMesh& mesh, const std::vector<std::uint8_t>& keep,
                         std::vector<std::uint8_t>* flags);

}  // namespace flexcast::repair
