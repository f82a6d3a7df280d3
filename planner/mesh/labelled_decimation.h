#pragma once
// Coarsening of a mesh whose faces carry labels (patch ids), for a cheaper simulation mesh. Edge
// collapses (OpenMesh's decimater) run shortest edge first, so the triangles stay about uniform,
// refuse triangles thinner than 1:5 and normal flips over 45°, and a collapse is taken only if
// it leaves the set of labels around every vertex unchanged, so each
// label region keeps its topology, junctions of three or more regions stay exactly where they
// are, and the border between two regions only gets coarser along itself. Optionally two
// junctions joined by one short border edge merge into one point (the shorter border between
// them vanishes), so close junctions do not leave sub-length edges behind.

#include <array>
#include <cstdint>
#include <vector>

#include "planner/mesh/indexed_mesh.h"

namespace flexcast {

/// A coarsened labelled mesh.
struct LabelledDecimation {
  IndexedMesh mesh;                          ///< the coarse mesh, same units as the input
  std::vector<std::int32_t> labels;          ///< label of every coarse face
  std::vector<std::uint32_t> source_vertex;  ///< input index of every coarse vertex
  /// Junction merges in collapse order: (input vertex that went, input vertex it joined).
  std::vector<std::array<std::uint32_t, 2>> merged_junctions;
};

/// Collapses edges of the closed manifold `mesh`, shortest first, until it has at most
/// `target_faces` faces or no allowed collapse is left; with `min_edge` > 0 only edges shorter
/// than it collapse; with `merge_junctions` two junctions joined by such an edge may merge. Every
/// label keeps at least two faces. InvalidMesh if `labels` does not match the faces or the mesh
/// is not manifold.
LabelledDecimation decimate_keeping_labels(const IndexedMesh& mesh,
                                           const std::vector<std::int32_t>& labels,
                                           std::size_t target_faces, double min_edge = 0,
                                           bool merge_junctions = false);

}  // namespace flexcast
