#pragma once
// A mold piece cut out of the cast surface: a subset of its faces, with optional cuts inside the
// piece (edges along which the mold is slit open, so the vertices there are split in two).
// The extraction simulation runs on the piece's own IndexedMesh; the maps lead back to the cast.

#include <array>
#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// An undirected mesh edge given by its two vertex indices.
using MeshEdge = std::array<std::uint32_t, 2>;

/// The piece as a mesh of its own plus the maps back to the surface it was cut from.
struct MoldPiece {
  IndexedMesh mesh;                          ///< piece faces; vertices split along inner cuts
  std::vector<std::uint32_t> source_face;    ///< surface face of every piece face
  std::vector<std::uint32_t> source_vertex;  ///< surface vertex of every piece vertex
};

/// Builds the piece made of `faces` of `surface`, slit open along `cut_edges` (edges between two
/// faces of the piece; other edges are ignored). UsageError naming the index if a face is out of
/// range.
MoldPiece make_mold_piece(const IndexedMesh& surface, const std::vector<std::uint32_t>& faces,
                          const std::vector<MeshEdge>& cut_edges = {});

}  // namespace flexcast
