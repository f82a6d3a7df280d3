#pragma once
// Coarsening of a mesh whose faces carry labels (patch ids), for a cheaper simulation mesh. Edge
// collapses (OpenMesh's decimater) run shortest edge first, so the triangles stay about uniform,
// refuse triangles thinner than 1:5 and normal flips over 45°, and a collapse is taken only if
// it leaves the set of labels around every vertex unchanged, so each
// label region keeps its topology, junctions of three or more regions stay exactly where they
// are, and the border between two regions only gets coarser along itself.

#include <cstdint>
#include <vector>

#include "mesh/indexed_mesh.h"

namespace flexcast {

/// A coarsened labelled mesh.
struct LabelledDecimation {
  IndexedMesh mesh;                          ///< the coarse mesh, same units as the input
  std::vector<std::int32_t> labels;          ///< label of every coarse face
  std::vector<std::uint32_t> source_vertex;  ///< input index of every coarse vertex
};

/// Collapses edges of the closed manifold `mesh`, shortest first, until it has at most
/// `target_faces` faces or no allowed collapse is left; with `min_edge` > 0 only edges shorter
/// than it collapse. Every label keeps at least two faces. InvalidMesh if `labels` does not match
/// the faces or the mesh is not manifold.
LabelledDecimation decimate_keeping_labels(const IndexedMesh& mesh, const std::vector<std::int32_t>& labels,
                                           std::size_t target_faces, double min_edge = 0);

}  // namespace flexcast
