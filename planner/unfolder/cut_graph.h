#pragma once
// The candidate cuts of a patch layout (seed 2.2.1): PatchGen's boundary polylines χ_ij
// (patchgen/patch_boundaries.h) with what the Unfolder needs on top: the mesh edges of every
// polyline and the faces on each side of them.

#include <array>
#include <cstdint>
#include <vector>

#include "planner/extraction/mold_piece.h"
#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// One candidate cut: a chain of mesh edges between two patches.
struct CutPolyline {
  std::array<std::int32_t, 2> patches{-1, -1};  ///< the two patches it separates (i < j)
  std::vector<MeshEdge> edges;                  ///< mesh edges along it, in chain order
  std::vector<std::uint32_t> vertices;  ///< vertex chain (edges + 1 entries; closed: first == last)
  std::vector<std::array<std::uint32_t, 2>> edge_faces;  ///< the two faces of every edge
  std::vector<std::uint32_t> side_faces;  ///< faces adjacent to its edges (both sides), sorted
  double length_mm = 0;                   ///< polyline length
};

/// All candidate cuts of a layout.
struct CutGraph {
  std::vector<CutPolyline> polylines;  ///< candidate cuts, in a deterministic order
  double total_length_mm = 0;          ///< sum of polyline lengths
};

/// Builds the candidate cuts of `patch_of_face` on a closed manifold mesh (mm). InvalidMesh if
/// the mesh is not closed and manifold or the patch array does not match the faces.
CutGraph build_cut_graph(const IndexedMesh& mesh_mm,
                         const std::vector<std::int32_t>& patch_of_face);

}  // namespace flexcast
