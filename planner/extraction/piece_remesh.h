#pragma once
// Uniform refinement of a mold piece for the simulation (the seed remeshes every patch so the
// physics has enough, well-shaped degrees of freedom): edges longer than 4/3 of the target are
// split at their midpoint, longest first, until none is left. Vertices stay on the input faces,
// so every simulation triangle lies inside exactly one input face and results map back exactly.

#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// Options of the piece remesher.
struct PieceRemeshOptions {
  double target_edge_mm = 0;       ///< wanted edge length, mm; 0 keeps the input triangles
  std::size_t max_faces = 200000;  ///< refinement stops before the piece exceeds this many faces
};

/// The simulation mesh and its map back to the input piece.
struct PieceRemeshResult {
  IndexedMesh mesh;                        ///< refined piece (input vertices keep their indices)
  std::vector<std::uint32_t> source_face;  ///< input face containing every output face
};

/// Refines `piece` so no edge is longer than 4/3 of the target (within `max_faces`).
PieceRemeshResult remesh_piece(const IndexedMesh& piece, const PieceRemeshOptions& options = {});

}  // namespace flexcast
